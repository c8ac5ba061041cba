cmake_minimum_required(VERSION 3.20)
project(crawlsim VERSION 0.1.0 LANGUAGES CXX)

# Simbody 3.7's headers do not compile as C++20 with GCC 12 (measured: errors in its
# SimTKcommon headers), so the project stays on C++17.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CRAWLSIM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CRAWLSIM_WERROR "Treat warnings as errors" OFF)
option(CRAWLSIM_BUILD_TESTS "Build the test suite" ON)

# Simbody: a Release (-DNDEBUG) build of Debian's own 3.7 source made by
# tools/build_simbody.sh when CRAWLSIM_SIMBODY_PREFIX names one (about 2x faster dynamics:
# Debian's package keeps Simbody's internal asserts on), else the system libsimbody-dev.
set(CRAWLSIM_SIMBODY_PREFIX "" CACHE PATH
    "Prefix of a Release Simbody 3.7 (tools/build_simbody.sh); empty: the system package")
set(CRAWLSIM_SIMBODY_BUILD system)
# Simbody_DIR is cached: forget it when it belongs to the other choice.
if(Simbody_DIR)
  string(FIND "${Simbody_DIR}" "${CRAWLSIM_SIMBODY_PREFIX}" _at)
  if((CRAWLSIM_SIMBODY_PREFIX AND NOT _at EQUAL 0) OR
     (NOT CRAWLSIM_SIMBODY_PREFIX AND NOT Simbody_DIR MATCHES "^/usr/"))
    unset(Simbody_DIR CACHE)
  endif()
endif()
if(CRAWLSIM_SIMBODY_PREFIX)
  find_package(Simbody 3.7 CONFIG PATHS "${CRAWLSIM_SIMBODY_PREFIX}" NO_DEFAULT_PATH)
  if(Simbody_FOUND)
    set(CRAWLSIM_SIMBODY_BUILD release)
  else()
    message(WARNING "No Simbody under CRAWLSIM_SIMBODY_PREFIX=${CRAWLSIM_SIMBODY_PREFIX}; "
                    "using the system package")
    unset(Simbody_DIR CACHE)
  endif()
endif()
if(NOT Simbody_FOUND)
  find_package(Simbody 3.7 REQUIRED CONFIG)
endif()
message(STATUS "Simbody: ${CRAWLSIM_SIMBODY_BUILD} (${Simbody_DIR})")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# URDF files: an XML parser that keeps every element's line (the reader's error messages).
find_package(tinyxml2 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
# The C++ build of Lua: Lua errors unwind C++ frames (destructors run).
pkg_check_modules(LUA REQUIRED IMPORTED_TARGET lua5.4-c++)
# BSD line editor with a readline API (GNU readline is GPL-3): the REPL's line editing.
pkg_check_modules(LIBEDIT REQUIRED IMPORTED_TARGET libedit)

set(CRAWLSIM_WARNINGS -Wall -Wextra -Wpedantic -Wno-unused-parameter)
if(CRAWLSIM_WERROR)
  list(APPEND CRAWLSIM_WARNINGS -Werror)
endif()
if(CRAWLSIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12 prints -Warray-bounds (Simbody's Row/Vec indexing) and -Wmaybe-uninitialized
  # (libstdc++'s std::regex) on those headers inlined into ours under this instrumentation
  # only: the Release build with the same warning flags prints none. 161 of them buried any
  # warning of our own in the sanitizer build's log.
  add_compile_options(-Wno-array-bounds -Wno-maybe-uninitialized)
endif()

# The layers, one target each, dependencies one way (bottom first). Each folder is one
# target; tools/check_layers.py (test `layers`) fails on an include against this order.
#   model      plain types: limbs, joints, contact sites, sensors, the robot's numbers
#   control    the controller (CPG, primitives, IK, decision layer): Eigen only
#   params     the registry of live tunables over the controller's parameters
#   physics    the Simbody crawler; Simbody and its precompiled header stay private
#   sim        one run: physics + controller + metrics, the step Runner, logs, summary
#   viz        the 3D view: feeds the physics' visualizer what the run knows (marks, contacts)
#   scripting  bindings/: the Lua sandbox, the scenario API, Lua model files
#   app        the commands
function(crawlsim_layer name)
  target_compile_options(${name} PRIVATE ${CRAWLSIM_WARNINGS})
  target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
endfunction()

add_library(crawlsim_model STATIC src/model/RobotModel.cpp src/model/UrdfReader.cpp src/model/UrdfCrawlerSpec.cpp)
crawlsim_layer(crawlsim_model)
target_link_libraries(crawlsim_model PUBLIC Eigen3::Eigen PRIVATE tinyxml2::tinyxml2)

add_library(crawlsim_control STATIC
  src/control/Cpg.cpp
  src/control/ArmKinematics.cpp
  src/control/SupportPolygon.cpp
  src/control/StanceGrip.cpp
  src/control/DecisionLayer.cpp
  src/control/Controller.cpp)
crawlsim_layer(crawlsim_control)
target_link_libraries(crawlsim_control PUBLIC crawlsim_model Eigen3::Eigen)

add_library(crawlsim_params STATIC src/params/ParamRegistry.cpp src/params/ScenarioOptions.cpp)
crawlsim_layer(crawlsim_params)
target_link_libraries(crawlsim_params PUBLIC crawlsim_control)

add_library(crawlsim_physics STATIC src/physics/CrawlerSystem.cpp src/physics/CrawlerVisualizer.cpp src/physics/LinearlyImplicitEuler.cpp)
crawlsim_layer(crawlsim_physics)
# Simbody through its imported targets (headers as -isystem: no warnings), private: no
# header above this layer sees Simbody.
target_link_libraries(crawlsim_physics PUBLIC crawlsim_model PRIVATE crawlsim_urdf_multibody SimTKsimbody SimTKmath SimTKcommon)
target_precompile_headers(crawlsim_physics PRIVATE <Simbody.h>)
# The multibody of a URDF model (issue 15, first step): its interface is Simbody's own
# (tests and `crawlsim model-info` read SimTK states), so Simbody is public here only.
add_library(crawlsim_urdf_multibody STATIC src/physics/UrdfMultibody.cpp)
crawlsim_layer(crawlsim_urdf_multibody)
target_link_libraries(crawlsim_urdf_multibody PUBLIC crawlsim_model SimTKsimbody SimTKmath SimTKcommon)

add_library(crawlsim_sim STATIC
  src/sim/GaitMetrics.cpp
  src/sim/Simulation.cpp
  src/sim/TrajectoryLog.cpp
  src/sim/EventLog.cpp
  src/sim/RunSummary.cpp
  src/sim/Runner.cpp
  src/sim/ScenarioPort.cpp)
crawlsim_layer(crawlsim_sim)
target_link_libraries(crawlsim_sim PUBLIC crawlsim_physics crawlsim_control crawlsim_params
                      PRIVATE fmt::fmt nlohmann_json::nlohmann_json)
target_compile_definitions(crawlsim_sim PRIVATE CRAWLSIM_VERSION="${PROJECT_VERSION}"
                           CRAWLSIM_SIMBODY_BUILD="${CRAWLSIM_SIMBODY_BUILD}")

add_library(crawlsim_viz STATIC src/viz/CrawlerView.cpp)
crawlsim_layer(crawlsim_viz)
target_link_libraries(crawlsim_viz PUBLIC crawlsim_sim)

add_library(crawlsim_scripting STATIC
  bindings/LuaSandbox.cpp
  bindings/TableReader.cpp
  bindings/ApiNames.cpp
  bindings/LuaFormat.cpp
  bindings/ScenarioApi.cpp
  bindings/ScenarioSetup.cpp
  bindings/MarkApi.cpp
  bindings/TimerApi.cpp
  bindings/ParamApi.cpp
  bindings/SimView.cpp
  bindings/ExpectApi.cpp
  bindings/RuleApi.cpp
  bindings/EventApi.cpp
  bindings/ProtectedGlobals.cpp
  bindings/ModelLoader.cpp)
crawlsim_layer(crawlsim_scripting)
target_include_directories(crawlsim_scripting PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/bindings)
target_link_libraries(crawlsim_scripting PUBLIC crawlsim_sim PkgConfig::LUA PRIVATE fmt::fmt)
# Where a bare model name (scenario{ model = "icub_v1" }) is looked up, besides the scenario's ../models.
target_compile_definitions(crawlsim_scripting PRIVATE CRAWLSIM_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")

# The commands: everything but main(), so that tests link the same code.
add_library(crawlsim_core STATIC
  src/app/ScenarioSession.cpp
  src/app/RunCommand.cpp
  src/app/FigureData.cpp
  src/app/LineEditor.cpp
  src/app/ReplCommand.cpp
  src/app/SnapshotCommand.cpp
  src/app/SweepCommand.cpp
  src/app/ModelInfoCommand.cpp
)
crawlsim_layer(crawlsim_core)
target_compile_definitions(crawlsim_core PUBLIC
  CRAWLSIM_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models"
  CRAWLSIM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  CRAWLSIM_VERSION="${PROJECT_VERSION}"
  CRAWLSIM_SIMBODY_BUILD="${CRAWLSIM_SIMBODY_BUILD}")
target_link_libraries(crawlsim_core PUBLIC crawlsim_scripting crawlsim_viz crawlsim_urdf_multibody
  fmt::fmt nlohmann_json::nlohmann_json CLI11::CLI11 PkgConfig::LIBEDIT)

# An installed crawlsim still finds a Release Simbody outside the system paths.
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)
add_executable(crawlsim src/app/main.cpp)
target_link_libraries(crawlsim PRIVATE crawlsim_core)
target_compile_options(crawlsim PRIVATE ${CRAWLSIM_WARNINGS})

if(CRAWLSIM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
