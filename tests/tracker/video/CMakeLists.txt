# Frame sources (CPU, also under ASan + UBSan): a video file written here with OpenCV, image sequences, host
# buffers, bad input; and the dlib landmark detector on engine renders of the reference head (vulkan).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
persona_add_test(video_frames_tests
  SOURCES frames_test.cpp
  LIBS persona::video persona::audio ${OpenCV_LIBS}
  LABELS cpu SANITIZE)
target_include_directories(video_frames_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# Pupils on drawn eyes (CPU, also under ASan + UBSan).
persona_add_test(video_pupils_tests
  SOURCES pupils_test.cpp
  LIBS persona::video ${OpenCV_LIBS}
  LABELS cpu SANITIZE)
target_include_directories(video_pupils_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

if(PERSONA_SANITIZE_ONLY OR NOT TARGET persona_reference_head_assets OR NOT TARGET persona_engine)
  return()
endif()
persona_add_test(video_landmarks_tests
  SOURCES landmarks_test.cpp
  # dlib-1.pc lists BLAS/LAPACK by path (link options, placed before the objects): name them again.
  LIBS persona::video persona::reference_head persona::engine PkgConfig::DLIB blas lapack
  LABELS vulkan)
add_dependencies(video_landmarks_tests persona_reference_head_assets)
# The packed shape predictor is the detector's own (tracker/video), compared with dlib's here.
target_include_directories(video_landmarks_tests PRIVATE ${PROJECT_SOURCE_DIR}/tracker/video)
target_include_directories(video_landmarks_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(video_landmarks_tests PRIVATE ${OpenCV_LIBS})
