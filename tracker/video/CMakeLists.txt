# persona_video: frames in (OpenCV: video files, image sequences, host buffers).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
add_library(persona_video frames.cpp)
add_library(persona::video ALIAS persona_video)
target_include_directories(persona_video PUBLIC ${PROJECT_SOURCE_DIR}/tracker/include)
target_include_directories(persona_video SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(persona_video PUBLIC persona::core PRIVATE ${OpenCV_LIBS})
persona_target_defaults(persona_video)
