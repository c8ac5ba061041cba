cmake_minimum_required(VERSION 3.20)
project(crawlsim VERSION 0.1.0 LANGUAGES CXX)

# Simbody 3.7's headers do not compile as C++20 with GCC 12 (SIMBODY_NOTES.md).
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
endif()

# Everything but main(), so that tests link the same code.
add_library(crawlsim_core STATIC
  bindings/LuaSandbox.cpp
  bindings/TableReader.cpp
  bindings/ScenarioApi.cpp
  src/model/ModelLoader.cpp
  src/model/UrdfReader.cpp
  src/control/Cpg.cpp
  src/control/ArmKinematics.cpp
  src/control/SupportPolygon.cpp
  src/control/DecisionLayer.cpp
  src/control/Controller.cpp
  src/params/ParamRegistry.cpp
  src/physics/CrawlerSystem.cpp
  src/physics/UrdfMultibody.cpp
  src/sim/GaitMetrics.cpp
  src/sim/Simulation.cpp
  src/sim/TrajectoryLog.cpp
  src/sim/EventLog.cpp
  src/sim/RunSummary.cpp
  src/app/ScenarioSession.cpp
  src/app/RunCommand.cpp
  src/app/FigureData.cpp
  src/app/ReplCommand.cpp
  src/app/SnapshotCommand.cpp
  src/viz/CrawlerView.cpp
  src/app/SweepCommand.cpp
  src/app/ModelInfoCommand.cpp
)
target_include_directories(crawlsim_core PUBLIC src bindings)
target_compile_options(crawlsim_core PRIVATE ${CRAWLSIM_WARNINGS})
target_compile_definitions(crawlsim_core PUBLIC
  CRAWLSIM_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models"
  CRAWLSIM_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  CRAWLSIM_VERSION="${PROJECT_VERSION}"
  CRAWLSIM_SIMBODY_BUILD="${CRAWLSIM_SIMBODY_BUILD}")
# Simbody through its imported targets: its headers come in as -isystem (no warnings).
target_link_libraries(crawlsim_core PUBLIC
  SimTKsimbody SimTKmath SimTKcommon
  Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json CLI11::CLI11 PkgConfig::LUA PkgConfig::LIBEDIT)
target_link_libraries(crawlsim_core PUBLIC tinyxml2::tinyxml2)
target_precompile_headers(crawlsim_core PRIVATE <Simbody.h>)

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
