# persona_synth: speech with exact truth — flite speaks a text and its Segment relation gives each
# phone's end time — and scoring of phone alignments against such truth. Used by the demo (the line
# it speaks), the speech tests and the evaluation harness (bench/speech_eval).
add_library(persona_synth STATIC synth.cpp phone_scoring.cpp)
add_library(persona::synth ALIAS persona_synth)
target_include_directories(persona_synth PUBLIC ${PROJECT_SOURCE_DIR}/tracker/include)
target_link_libraries(persona_synth PUBLIC persona::core PRIVATE persona::flite)
persona_target_defaults(persona_synth)
