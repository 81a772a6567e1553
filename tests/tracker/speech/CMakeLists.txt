add_library(persona_flite_speech STATIC flite_speech.cpp)
target_link_libraries(persona_flite_speech PUBLIC persona::audio persona::synth persona::speech)
persona_target_defaults(persona_flite_speech)

persona_add_test(speech_test SOURCES speech_test.cpp LIBS persona::speech persona_flite_speech LABELS cpu)
persona_add_test(speech_text_test SOURCES text_test.cpp LIBS persona::speech LABELS cpu)
persona_add_test(speech_dev_test SOURCES speech_dev_test.cpp LIBS persona::speech persona::synth nlohmann_json::nlohmann_json LABELS shared)
if(TARGET speech_dev_test)  # not configured in the sanitizer-only build
  target_include_directories(speech_dev_test PRIVATE ${PROJECT_SOURCE_DIR}/tracker/speech/tools)
endif()
# A ratio to stock PocketSphinx decoding of the same clip, in the same process: a gross slowdown fails.
persona_add_test(speech_speed_test SOURCES speed_test.cpp LIBS persona::speech persona_flite_speech persona_pocketsphinx LABELS cpu)
persona_add_test(speech_robust_script_test SOURCES robust_script_test.cpp LIBS persona::speech persona::synth persona_flite_speech LABELS cpu)
persona_add_test(speech_long_script_test SOURCES long_script_test.cpp LIBS persona::speech persona::synth LABELS cpu)
persona_add_test(speech_speaker_test SOURCES speaker_test.cpp LIBS persona::speech persona::synth LABELS cpu)
persona_add_test(speech_mllr_test SOURCES mllr_test.cpp LIBS persona::speech LABELS cpu SANITIZE)
target_include_directories(speech_mllr_test PRIVATE ${PROJECT_SOURCE_DIR}/tracker/speech)
if(TARGET persona)
  add_test(NAME cli_speaker_profile_round_trip
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_speaker_test.sh $<TARGET_FILE:persona> ${CMAKE_CURRENT_BINARY_DIR}/cli-speaker)
  set_tests_properties(cli_speaker_profile_round_trip PROPERTIES LABELS cpu)
endif()
persona_add_test(speech_state_align_test SOURCES state_align_test.cpp LIBS persona::speech LABELS cpu SANITIZE)
target_include_directories(speech_state_align_test PRIVATE ${PROJECT_SOURCE_DIR}/tracker/speech)
persona_add_test(speech_streaming_test SOURCES streaming_test.cpp LIBS persona::speech persona::animation persona_flite_speech LABELS cpu)
if(TARGET speech_streaming_test)  # not in the sanitizer builds
  target_include_directories(speech_streaming_test PRIVATE ${PROJECT_SOURCE_DIR}/tracker/speech)
endif()
