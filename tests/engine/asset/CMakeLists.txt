persona_add_test(engine_asset_tests
  SOURCES test_avatars_test.cpp
  LIBS persona::asset persona::test_support
  LABELS cpu SANITIZE)
