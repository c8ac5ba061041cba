find_package(GTest REQUIRED)
include(GoogleTest)
# The controller's own tests link the control layer alone: no Simbody, no Lua
# (test `control_links_alone` checks the binary; a Simbody or Lua include would not compile).
set(CRAWLSIM_CONTROL_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/test_cpg.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_discrete.cpp
                           ${CMAKE_CURRENT_SOURCE_DIR}/test_mark_index.cpp ${CMAKE_CURRENT_SOURCE_DIR}/test_sensor_geometry.cpp
                           ${CMAKE_CURRENT_SOURCE_DIR}/test_stance_grip.cpp
                           ${CMAKE_CURRENT_SOURCE_DIR}/test_hand_contact_edges.cpp)
add_executable(crawlsim_control_tests ${CRAWLSIM_CONTROL_TESTS})
target_link_libraries(crawlsim_control_tests PRIVATE crawlsim_control GTest::gtest GTest::gtest_main)
target_compile_options(crawlsim_control_tests PRIVATE ${CRAWLSIM_WARNINGS})
gtest_discover_tests(crawlsim_control_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600)
add_test(NAME control_links_alone
         COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:crawlsim_control_tests>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_links_alone.cmake)
# Folders include each other only downwards (the layer order of CMakeLists.txt).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layers COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/check_layers.py
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})

file(GLOB CRAWLSIM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(REMOVE_ITEM CRAWLSIM_TEST_SOURCES ${CRAWLSIM_CONTROL_TESTS})
add_executable(crawlsim_tests ${CRAWLSIM_TEST_SOURCES})
target_link_libraries(crawlsim_tests PRIVATE crawlsim_core GTest::gtest GTest::gtest_main)
target_compile_options(crawlsim_tests PRIVATE ${CRAWLSIM_WARNINGS})
target_compile_definitions(crawlsim_tests PRIVATE CRAWLSIM_EXE="$<TARGET_FILE:crawlsim>")
add_dependencies(crawlsim_tests crawlsim)
# A hang guard, not a speed check: under ASan+UBSan with -j2 the firm palm's widened sweep
# (MarkEnvelopePlanned.OnTheFirmPalmNineInTenPointsAreReached) took 313-435 s on CI's machine.
gtest_discover_tests(crawlsim_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 1200)

# The scenario suite: every scenarios/*.lua is a CTest case that passes when its
# expectations hold (exit 0). Adding a file adds a test (re-globbed at build time).
file(GLOB CRAWLSIM_SCENARIOS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/scenarios/*.lua)
foreach(scenario ${CRAWLSIM_SCENARIOS})
  get_filename_component(name ${scenario} NAME_WE)
  add_test(NAME scenario.${name}
           COMMAND crawlsim run ${scenario} --quiet --out ${CMAKE_BINARY_DIR}/scenario_out/${name}
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(scenario.${name} PROPERTIES TIMEOUT 600 LABELS scenario)
endforeach()

# The Slurm job-array path for real: a single-node Slurm on 127.0.0.1 started by the test
# (root; slurm-wlm and munge from tools/setup.sh) runs a sharded sweep; merged = local run.
# It fails, never skips, when Slurm cannot start; its own waits end well inside TIMEOUT.
add_test(NAME slurm.sweep_array
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep.sh $<TARGET_FILE:crawlsim>
                 ${CMAKE_CURRENT_SOURCE_DIR}/data/slurm_sweep.lua 3
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(slurm.sweep_array PROPERTIES TIMEOUT 300 LABELS slurm)
