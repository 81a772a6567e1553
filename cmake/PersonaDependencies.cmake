# Every third-party dependency is found here, once, from Debian's packages (scripts/packages.txt).
# Third-party headers are SYSTEM includes so that our warning flags do not apply to them.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Vulkan REQUIRED)                 # headers + loader (volk loads entry points)
find_package(glm REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)                    # the log header formats with it
find_package(spdlog REQUIRED)                 # behind the log header, in core/src/log.cpp only
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(SOXR REQUIRED IMPORTED_TARGET soxr)
# A video file's own audio track (tracker/audio/video_audio.cpp).
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswresample)
pkg_check_modules(POCKETSPHINX REQUIRED IMPORTED_TARGET pocketsphinx sphinxbase)
pkg_check_modules(DLIB REQUIRED IMPORTED_TARGET dlib-1)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)

# volk ships as a single source file; compile it once into a static library.
find_path(VOLK_INCLUDE_DIR volk.h REQUIRED)
add_library(persona_volk STATIC ${VOLK_INCLUDE_DIR}/volk.c)
target_include_directories(persona_volk SYSTEM PUBLIC ${VOLK_INCLUDE_DIR})
target_link_libraries(persona_volk PUBLIC Vulkan::Headers ${CMAKE_DL_LIBS})
target_compile_definitions(persona_volk PUBLIC VK_NO_PROTOTYPES)
add_library(persona::volk ALIAS persona_volk)

# flite (speech synthesis for synthetic test speech, and its lexicon + letter-to-sound rules)
find_path(FLITE_INCLUDE_DIR flite/flite.h REQUIRED)
find_library(FLITE_LIB flite REQUIRED)
find_library(FLITE_LEX_LIB flite_cmulex REQUIRED)
find_library(FLITE_LANG_LIB flite_usenglish REQUIRED)
find_library(FLITE_KAL_LIB flite_cmu_us_kal REQUIRED)
find_library(FLITE_SLT_LIB flite_cmu_us_slt REQUIRED)
find_library(FLITE_RMS_LIB flite_cmu_us_rms REQUIRED)
find_library(FLITE_KAL16_LIB flite_cmu_us_kal16 REQUIRED)
find_library(FLITE_AWB_LIB flite_cmu_us_awb REQUIRED)
add_library(persona_flite INTERFACE)
target_include_directories(persona_flite SYSTEM INTERFACE ${FLITE_INCLUDE_DIR}/flite)
target_link_libraries(persona_flite INTERFACE ${FLITE_KAL_LIB} ${FLITE_SLT_LIB} ${FLITE_RMS_LIB} ${FLITE_KAL16_LIB} ${FLITE_AWB_LIB}
                      ${FLITE_LANG_LIB} ${FLITE_LEX_LIB} ${FLITE_LIB} m)
add_library(persona::flite ALIAS persona_flite)

# Where the packaged data lives; code gets these as compile definitions, tests as defaults.
set(PERSONA_POCKETSPHINX_MODEL_DIR "/usr/share/pocketsphinx/model/en-us" CACHE PATH "PocketSphinx en-us model folder")
set(PERSONA_DLIB_LANDMARK_MODEL "/usr/share/dlib/shape_predictor_68_face_landmarks.dat" CACHE FILEPATH "dlib 68-point model")
set(PERSONA_ASSIMP_MODELS_DIR "/usr/share/assimp/models" CACHE PATH "Debian assimp-testmodels folder")
