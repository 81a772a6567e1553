# persona_video: frames in (OpenCV: video files, image sequences, host buffers) and 68 facial landmarks
# per frame behind an interface (dlib: HOG detector to acquire, shape predictor to track).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
add_library(persona_video frames.cpp dlib_landmarks.cpp packed_shape_predictor.cpp pupils.cpp)
add_library(persona::video ALIAS persona_video)
target_include_directories(persona_video PUBLIC ${PROJECT_SOURCE_DIR}/tracker/include)
target_include_directories(persona_video SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# dlib-1.pc lists BLAS/LAPACK by path (link options, placed before the objects): name them again.
target_link_libraries(persona_video PUBLIC persona::core glm::glm
                      PRIVATE ${OpenCV_LIBS} PkgConfig::DLIB blas lapack)
target_compile_definitions(persona_video PRIVATE PERSONA_DLIB_LANDMARK_MODEL="${PERSONA_DLIB_LANDMARK_MODEL}")
persona_target_defaults(persona_video)
