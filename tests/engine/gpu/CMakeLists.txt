# Device tests (label vulkan: lavapipe, validation on) and the CPU-only parts (label cpu).
set(_gpu_test_defs
  PERSONA_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden"
  PERSONA_TEST_OUTPUT_DIR="${CMAKE_CURRENT_BINARY_DIR}/image-output")

persona_add_test(engine_gpu_tests
  SOURCES engine_test.cpp deform_test.cpp image_test.cpp host_device_test.cpp image_compare.cpp
  LIBS persona::engine persona::test_support PkgConfig::STB
  LABELS vulkan)
if(TARGET engine_gpu_tests)
  target_compile_definitions(engine_gpu_tests PRIVATE ${_gpu_test_defs})
endif()

# The missing-driver path runs in its own process: it points the loader at a driver file that does
# not exist before any Vulkan call (and so is not labelled vulkan, which would select lavapipe).
persona_add_test(engine_gpu_missing_device_tests
  SOURCES missing_device_test.cpp
  LIBS persona::engine
  LABELS cpu)
