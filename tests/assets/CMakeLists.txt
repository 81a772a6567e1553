# The generated reference head (assets/reference_head). Geometry and face-model tests run on the CPU;
# the dlib judge and the mouth close-ups render through the engine (label vulkan).
if(PERSONA_SANITIZE_ONLY OR NOT TARGET persona_reference_head_assets)
  return()
endif()
persona_add_test(reference_head_tests
  SOURCES reference_head_test.cpp
  LIBS persona::reference_head persona::asset nlohmann_json::nlohmann_json
  LABELS cpu)
add_dependencies(reference_head_tests persona_reference_head_assets)

if(TARGET persona_engine)
  persona_add_test(reference_head_dlib_tests
    SOURCES reference_head_dlib_test.cpp
    # dlib-1.pc lists BLAS/LAPACK by path (link options, placed before the objects): name them again.
    LIBS persona::reference_head persona::engine PkgConfig::DLIB blas lapack
    LABELS vulkan)
  add_dependencies(reference_head_dlib_tests persona_reference_head_assets)
  if(TARGET persona)
    target_compile_definitions(reference_head_dlib_tests PRIVATE PERSONA_CLI="$<TARGET_FILE:persona>")
    target_link_libraries(reference_head_dlib_tests PRIVATE nlohmann_json::nlohmann_json)
    add_dependencies(reference_head_dlib_tests persona)
  else()
    target_compile_definitions(reference_head_dlib_tests PRIVATE PERSONA_CLI="")
  endif()

  persona_add_test(reference_head_mouth_tests
    SOURCES reference_head_mouth_test.cpp
    LIBS persona::reference_head persona::engine glm::glm
    LABELS vulkan)
  add_dependencies(reference_head_mouth_tests persona_reference_head_assets)
endif()

persona_add_test(viseme_tests
  SOURCES viseme_test.cpp
  LIBS persona::reference_head persona::animation glm::glm
  LABELS cpu)
add_dependencies(viseme_tests persona_reference_head_assets)
