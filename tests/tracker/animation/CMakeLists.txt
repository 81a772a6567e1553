persona_add_test(animation_tests
  SOURCES phoneme_map_test.cpp box_solver_test.cpp animation_test.cpp animation_io_test.cpp
  LIBS persona::animation
  LABELS cpu SANITIZE)
if(TARGET persona_speech_eval_metrics)
  persona_add_test(speech_eval_metrics_tests
    SOURCES speech_eval_metrics_test.cpp
    LIBS persona_speech_eval_metrics
    LABELS cpu SANITIZE)
endif()
