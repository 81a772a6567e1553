# Frame sources (CPU): a video file written here with OpenCV, image sequences, host buffers, bad input.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
persona_add_test(video_frames_tests
  SOURCES frames_test.cpp
  LIBS persona::video persona::audio ${OpenCV_LIBS}
  LABELS cpu)
target_include_directories(video_frames_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
