persona_add_test(animation_tests
  SOURCES phoneme_map_test.cpp box_solver_test.cpp animation_test.cpp animation_io_test.cpp
  LIBS persona::animation
  LABELS cpu SANITIZE)
