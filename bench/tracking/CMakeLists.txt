# bench_tracking: per-frame landmarks and solve, identity fit and deformation transfer on renders of
# the reference head (results in docs/perf.md).
add_executable(bench_tracking bench_tracking.cpp)
target_link_libraries(bench_tracking PRIVATE persona::engine persona::reference_head persona::video persona::face
                      PkgConfig::DLIB blas lapack)
target_compile_definitions(bench_tracking PRIVATE
  PERSONA_ASSETS_BUILD_DIR="${PROJECT_BINARY_DIR}/assets"
  PERSONA_DLIB_LANDMARK_MODEL="${PERSONA_DLIB_LANDMARK_MODEL}")
add_dependencies(bench_tracking persona_reference_head_assets)
# The detector's packed shape predictor (tracker/video), timed beside dlib's own.
find_package(OpenCV REQUIRED COMPONENTS core imgproc)
target_include_directories(bench_tracking PRIVATE ${PROJECT_SOURCE_DIR}/tracker/video)
target_include_directories(bench_tracking SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(bench_tracking PRIVATE ${OpenCV_LIBS})
persona_target_defaults(bench_tracking)
