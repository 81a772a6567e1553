# persona_speech_eval: the speech stage on flite speech with exact phone times (docs/speech_eval.md).
add_library(persona_speech_eval_lib STATIC metrics.cpp generator.cpp)
target_include_directories(persona_speech_eval_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tracker/include)
target_link_libraries(persona_speech_eval_lib PUBLIC persona::core PRIVATE persona::flite)
persona_target_defaults(persona_speech_eval_lib)

add_executable(persona_speech_eval main.cpp)
target_link_libraries(persona_speech_eval PRIVATE persona_speech_eval_lib persona::core CLI11::CLI11 PkgConfig::SNDFILE)
target_compile_definitions(persona_speech_eval PRIVATE PERSONA_EVAL_SENTENCES="${CMAKE_CURRENT_SOURCE_DIR}/sentences.txt")
if(TARGET persona_speech AND TARGET persona_audio)
  target_link_libraries(persona_speech_eval PRIVATE persona_speech persona_audio)
  target_compile_definitions(persona_speech_eval PRIVATE PERSONA_EVAL_WITH_SPEECH)
endif()
persona_target_defaults(persona_speech_eval)
