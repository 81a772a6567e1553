persona_add_test(phone_scoring_tests SOURCES phone_scoring_test.cpp LIBS persona::synth LABELS cpu SANITIZE)
# flite itself is not built with the sanitizers, so synthesis is tested in the normal build only.
persona_add_test(synth_tests SOURCES synth_test.cpp LIBS persona::synth persona::animation LABELS cpu)
