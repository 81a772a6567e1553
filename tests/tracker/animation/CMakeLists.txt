persona_add_test(animation_tests
  SOURCES phoneme_map_test.cpp box_solver_test.cpp animation_test.cpp animation_io_test.cpp
  LIBS persona::animation
  LABELS cpu SANITIZE)
# The evaluation harness's metrics (bench/speech_eval), compiled in so that they are also sanitised.
persona_add_test(speech_eval_metrics_tests
  SOURCES speech_eval_metrics_test.cpp ${PROJECT_SOURCE_DIR}/bench/speech_eval/metrics.cpp
  LIBS persona::core
  LABELS cpu SANITIZE)
if(TARGET speech_eval_metrics_tests)
  target_include_directories(speech_eval_metrics_tests PRIVATE ${PROJECT_SOURCE_DIR}/bench/speech_eval
                             ${PROJECT_SOURCE_DIR}/tracker/include)
endif()
# The flite generator (not sanitised: flite itself is not built with the sanitizers).
if(TARGET persona_speech_eval_lib)
  persona_add_test(speech_eval_generator_tests
    SOURCES speech_eval_generator_test.cpp
    LIBS persona_speech_eval_lib persona::animation
    LABELS cpu)
endif()
