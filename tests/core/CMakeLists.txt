persona_add_test(core_tests SOURCES blendshapes_test.cpp error_test.cpp LIBS persona::core LABELS cpu SANITIZE)
