# The runtime (runtime/): its latest-value buffer, the C++ API on real speech, the C API through
# libpersona.so, a Vulkan render, and the threads stress test that scripts/test.sh also runs under
# ThreadSanitizer.
persona_add_test(runtime_latest_value_tests SOURCES latest_value_test.cpp LIBS persona::runtime LABELS cpu TSAN)
persona_add_test(runtime_tests SOURCES runtime_test.cpp LIBS persona::runtime persona::synth LABELS cpu)
persona_add_test(runtime_c_api_tests SOURCES c_api_test.cpp LIBS persona::persona persona::synth persona::core
                 LABELS cpu)
persona_add_test(runtime_render_tests SOURCES runtime_render_test.cpp LIBS persona::runtime persona::synth
                 LABELS vulkan)
persona_add_test(runtime_stress_tests SOURCES runtime_stress_test.cpp LIBS persona::persona persona::synth
                 persona::core LABELS vulkan TSAN)
