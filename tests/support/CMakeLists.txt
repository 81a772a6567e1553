# persona_test_support: meshes built in code for tests and benchmarks (tests/support/test_avatars.h).
add_library(persona_test_support STATIC test_avatars.cpp benchmark_avatar.cpp gltf_writer.cpp memory_traffic.cpp)
add_library(persona::test_support ALIAS persona_test_support)
target_include_directories(persona_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(persona_test_support PUBLIC persona::asset persona::core glm::glm PRIVATE TinyGLTF::TinyGLTF)
persona_target_defaults(persona_test_support)

# persona_png_compare: two screenshots' difference over a box, for the samples' tests (tests/samples).
if(NOT PERSONA_SANITIZE_ONLY)
  add_executable(persona_png_compare png_compare.cpp)
  target_link_libraries(persona_png_compare PRIVATE PkgConfig::STB)
  persona_target_defaults(persona_png_compare)
endif()
