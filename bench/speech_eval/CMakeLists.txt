# persona_speech_eval: the speech stage on flite speech with exact phone times (docs/speech_eval.md).
add_executable(persona_speech_eval main.cpp)
target_link_libraries(persona_speech_eval PRIVATE persona::synth persona::speech persona::audio persona::animation persona::core
                      CLI11::CLI11)
target_compile_definitions(persona_speech_eval PRIVATE PERSONA_EVAL_SENTENCES="${CMAKE_CURRENT_SOURCE_DIR}/sentences.txt"
  PERSONA_EVAL_SPEAKER_LINES="${CMAKE_CURRENT_SOURCE_DIR}/speaker_lines.txt")
persona_target_defaults(persona_speech_eval)
