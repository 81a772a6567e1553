cmake_minimum_required(VERSION 3.25)
# RelWithDebInfo (the default build) keeps line tables only: backtraces and profiles still name
# functions, files and lines, and the build takes a quarter less time with objects a third the size
# (measured on samples/cli/batch_command.cpp: 19 s against 26 s). Debug keeps full debug information.
# A -DCMAKE_CXX_FLAGS_RELWITHDEBINFO=... of one's own wins.
set(CMAKE_C_FLAGS_RELWITHDEBINFO_INIT "-O2 -g1 -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO_INIT "-O2 -g1 -DNDEBUG")
project(persona VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(PERSONA_WERROR "Treat compiler warnings as errors" OFF)
option(PERSONA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PERSONA_TSAN "Build with ThreadSanitizer" OFF)
option(PERSONA_SANITIZE_ONLY "Configure only the libraries and the tests labelled 'sanitize' (or 'tsan' with PERSONA_TSAN)" OFF)
option(PERSONA_BUILD_TESTS "Build the tests" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(PersonaDefaults)
include(PersonaDependencies)
include(PersonaShaders)

# Data flows one way: input -> tracker -> face state (core) -> retarget -> engine -> image;
# runtime/ joins the tracker and the engine for a host (a worker thread, the C API).
add_subdirectory(core)
add_subdirectory(shaders)
add_subdirectory(engine)
add_subdirectory(tracker)
add_subdirectory(assets)
add_subdirectory(runtime)
if(NOT PERSONA_SANITIZE_ONLY)
  add_subdirectory(samples)
  add_subdirectory(bench)
endif()
if(PERSONA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
