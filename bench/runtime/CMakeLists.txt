add_executable(persona_runtime_bench runtime_bench.cpp)
target_link_libraries(persona_runtime_bench PRIVATE persona::runtime persona::synth CLI11::CLI11)
persona_target_defaults(persona_runtime_bench)
