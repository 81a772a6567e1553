persona_add_test(engine_asset_tests
  SOURCES test_avatars_test.cpp gltf_corpus_test.cpp deform_test.cpp gltf_loader_test.cpp
    animation_test.cpp retarget_test.cpp
  LIBS persona::asset persona::test_support nlohmann_json::nlohmann_json
  LABELS cpu SANITIZE)
# The glTF animation export on the reference head the build generates (hence not in the sanitizer
# build, which does not generate it).
persona_add_test(gltf_export_tests
  SOURCES gltf_export_test.cpp
  LIBS persona::asset persona::test_support TinyGLTF::TinyGLTF
  LABELS cpu)
if(TARGET persona_reference_head_assets AND TARGET gltf_export_tests)
  add_dependencies(gltf_export_tests persona_reference_head_assets)
endif()
