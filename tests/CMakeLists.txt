# Tests mirror the source folders. Labels:
#   cpu      pure CPU tests
#   vulkan   need a Vulkan device (lavapipe); validation layers are on and any message fails
#   sanitize also built and run under ASan + UBSan by scripts/test.sh
#   tsan     also built and run under ThreadSanitizer by scripts/test.sh (the runtime's threads)
#   shared   use ../shared/data beside the checkout and skip (GTEST_SKIP) when it is absent
include(GoogleTest)

set(PERSONA_TEST_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
set(PERSONA_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data")
set(PERSONA_LAVAPIPE_ICD "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")

# The sanitizer build (scripts/test.sh) builds only this target: the tests labelled 'sanitize'.
add_custom_target(persona_sanitize_tests)
# ... and the ThreadSanitizer build this one: the tests labelled 'tsan'.
add_custom_target(persona_tsan_tests)

# persona_add_test(<name> SOURCES ... [LIBS ...] [LABELS ...] [SANITIZE] [TSAN])
function(persona_add_test name)
  cmake_parse_arguments(T "SANITIZE;TSAN;SERIAL" "" "SOURCES;LIBS;LABELS" ${ARGN})
  # A sanitizer build configures both kinds (other folders' CMakeLists refer to them) and builds only
  # its own target's.
  if(PERSONA_SANITIZE_ONLY AND NOT T_SANITIZE AND NOT T_TSAN)
    return()
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    PERSONA_TEST_DATA_DIR="${PERSONA_TEST_DATA_DIR}"
    PERSONA_SHARED_DATA_DIR="${PERSONA_SHARED_DATA_DIR}"
    PERSONA_ASSIMP_MODELS_DIR="${PERSONA_ASSIMP_MODELS_DIR}"
    PERSONA_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
    PERSONA_ASSETS_BUILD_DIR="${PROJECT_BINARY_DIR}/assets"
    PERSONA_POCKETSPHINX_MODEL_DIR="${PERSONA_POCKETSPHINX_MODEL_DIR}"
    PERSONA_DLIB_LANDMARK_MODEL="${PERSONA_DLIB_LANDMARK_MODEL}")
  persona_target_defaults(${name})
  set(labels ${T_LABELS})
  if(T_SANITIZE)
    list(APPEND labels sanitize)
    add_dependencies(persona_sanitize_tests ${name})
  endif()
  if(T_TSAN)
    list(APPEND labels tsan)
    add_dependencies(persona_tsan_tests ${name})
  endif()
  # CMake 3.25's gtest_discover_tests splits list-valued PROPERTIES, so each test gets one label
  # joined with '-' (ctest -L takes a regex: -L sanitize still selects "cpu-sanitize"), and each
  # environment variable goes in its own single-valued property.
  list(JOIN labels "-" label)
  set(props LABELS "${label}")
  if("vulkan" IN_LIST labels)
    # Always lavapipe, so images are comparable to the goldens on every machine; validation on.
    set(props ${props} ENVIRONMENT "VK_ICD_FILENAMES=${PERSONA_LAVAPIPE_ICD}"
              ENVIRONMENT_MODIFICATION "PERSONA_VALIDATION=set:1")
  endif()
  if(T_SERIAL)  # timed against a baseline of the same run: no other test may load the CPUs beside it
    set(props ${props} RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

# support/ (test meshes shared by many tests) first, then every tests/<module>/... folder that has a
# CMakeLists.txt (each is owned by its module).
add_subdirectory(support)
file(GLOB _test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS _test_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT dir STREQUAL "${CMAKE_CURRENT_SOURCE_DIR}/support")
    add_subdirectory(${dir})
  endif()
endforeach()
