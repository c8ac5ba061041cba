# crawlsim_bench: speed and accuracy benchmark of the crawl (issue 6). Not a test: it
# measures wall-clock time. Run build/bench/crawlsim_bench [SCENARIO.lua] [--repeat N].
add_executable(crawlsim_bench crawl_bench.cpp)
target_link_libraries(crawlsim_bench PRIVATE crawlsim_core)
target_compile_options(crawlsim_bench PRIVATE ${CRAWLSIM_WARNINGS})

# urdf_crawl_posture: the crawl posture of a URDF iCub and the torques to hold it (issue 15).
add_executable(urdf_crawl_posture urdf_crawl_posture.cpp)
target_link_libraries(urdf_crawl_posture PRIVATE crawlsim_core)
target_compile_options(urdf_crawl_posture PRIVATE ${CRAWLSIM_WARNINGS})

# crawlsim_marks_bench: load time and RTF of a course of many marks (issue 14, part 5).
add_executable(crawlsim_marks_bench marks_bench.cpp)
target_link_libraries(crawlsim_marks_bench PRIVATE crawlsim_core)
target_compile_options(crawlsim_marks_bench PRIVATE ${CRAWLSIM_WARNINGS})

# urdf_arm_model_diag: the controller's arm model against the URDF iCub's kinematics (issue 15).
add_executable(urdf_arm_model_diag urdf_arm_model_diag.cpp)
target_link_libraries(urdf_arm_model_diag PRIVATE crawlsim_core)
target_compile_options(urdf_arm_model_diag PRIVATE ${CRAWLSIM_WARNINGS})
