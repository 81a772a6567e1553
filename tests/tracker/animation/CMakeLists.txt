persona_add_test(animation_tests
  SOURCES phoneme_map_test.cpp box_solver_test.cpp animation_test.cpp animation_io_test.cpp
  LIBS persona::animation
  LABELS cpu SANITIZE)
# A ratio to a fixed dense solve per frame, in the same process: a gross slowdown fails (not under
# the sanitizers, which slow the two sides differently).
persona_add_test(animation_speed_test SOURCES speed_test.cpp LIBS persona::animation LABELS cpu)
