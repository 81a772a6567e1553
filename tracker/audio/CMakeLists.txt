# persona_audio: files in (libsndfile; a video's audio track through libavformat/libavcodec), 16 kHz mono
# out (soxr), voice activity.
add_library(persona_audio audio.cpp video_audio.cpp vad.cpp)
add_library(persona::audio ALIAS persona_audio)
target_include_directories(persona_audio PUBLIC ${PROJECT_SOURCE_DIR}/tracker/include)
target_link_libraries(persona_audio PUBLIC persona::core PRIVATE PkgConfig::SNDFILE PkgConfig::SOXR PkgConfig::LIBAV)
persona_target_defaults(persona_audio)
