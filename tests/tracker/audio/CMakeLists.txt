persona_add_test(audio_test SOURCES audio_test.cpp video_audio_test.cpp LIBS persona::audio PkgConfig::SNDFILE LABELS cpu SANITIZE)
