persona_add_test(engine_asset_tests
  SOURCES test_avatars_test.cpp gltf_corpus_test.cpp deform_test.cpp gltf_loader_test.cpp
    animation_test.cpp retarget_test.cpp
  LIBS persona::asset persona::test_support nlohmann_json::nlohmann_json
  LABELS cpu SANITIZE)
