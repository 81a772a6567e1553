# bench_engine: frame and compute-pass timings of the Vulkan engine (results in docs/perf.md).
# Uses the benchmark avatar from tests/support, so it needs the tests configured.
if(PERSONA_BUILD_TESTS)
  add_executable(bench_engine bench_engine.cpp)
  target_link_libraries(bench_engine PRIVATE persona::engine persona::test_support)
  persona_target_defaults(bench_engine)
endif()
