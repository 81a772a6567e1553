# persona_speech: words and timed phones from speech (PocketSphinx; flite's lexicon + LTS rules).
# Debian's sphinxbase.pc names /usr/include/sphinxbase, which does not exist (the headers live under
# the multiarch folder): use the pkg-config results without the missing folder.
set(_ps_includes)
foreach(dir IN LISTS POCKETSPHINX_INCLUDE_DIRS)
  if(IS_DIRECTORY "${dir}")
    list(APPEND _ps_includes "${dir}")
  endif()
endforeach()
add_library(persona_pocketsphinx INTERFACE)
target_include_directories(persona_pocketsphinx SYSTEM INTERFACE ${_ps_includes})
target_link_libraries(persona_pocketsphinx INTERFACE ${POCKETSPHINX_LINK_LIBRARIES})

add_library(persona_speech engine.cpp decoder_pool.cpp transcript_align.cpp mismatch.cpp recognition.cpp long_audio.cpp speaker_adaptation.cpp state_align.cpp cmudict.cpp adaptation.cpp speaker_profile.cpp lexicon.cpp text.cpp script_split.cpp ps_internal.cpp
            streaming.cpp stream_frames.cpp)
add_library(persona::speech ALIAS persona_speech)
target_include_directories(persona_speech PUBLIC ${PROJECT_SOURCE_DIR}/tracker/include)
target_link_libraries(persona_speech PUBLIC persona::core persona::audio persona::animation
                      PRIVATE persona_pocketsphinx PkgConfig::SOXR persona::flite Threads::Threads Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(persona_speech PRIVATE
  PERSONA_POCKETSPHINX_MODEL_DIR="${PERSONA_POCKETSPHINX_MODEL_DIR}")
persona_target_defaults(persona_speech)

# Measurement tool for docs/speech.md (recognition WER against stock pocketsphinx_continuous).
add_executable(persona_speech_wer tools/speech_wer.cpp)
target_link_libraries(persona_speech_wer PRIVATE persona::speech persona::audio persona::synth)
persona_target_defaults(persona_speech_wer)

# Measurement tool for docs/speech.md (known-script mode on real speech: fallbacks, word boundaries
# against the reference alignments, wrong scripts caught, speed).
add_executable(persona_align_eval tools/align_eval.cpp)
target_link_libraries(persona_align_eval PRIVATE persona::speech persona::audio nlohmann_json::nlohmann_json)
persona_target_defaults(persona_align_eval)

# Measurement tool for docs/speech.md "Streaming" (AudioStream against the offline path on the same speech).
add_executable(persona_stream_eval tools/stream_eval.cpp)
target_link_libraries(persona_stream_eval PRIVATE persona::speech persona::animation persona::audio persona::synth CLI11::CLI11)
target_compile_definitions(persona_stream_eval PRIVATE
  PERSONA_EVAL_SENTENCES="${PROJECT_SOURCE_DIR}/bench/speech_eval/sentences.txt"
  PERSONA_PHONEME_MAP="${PROJECT_SOURCE_DIR}/assets/phoneme_map/phone_to_units.json")
persona_target_defaults(persona_stream_eval)
