# The closed-loop benchmark on a short clip (renders on lavapipe, label vulkan).
if(TARGET persona_closed_loop)
  persona_add_test(closed_loop_test SOURCES closed_loop_test.cpp LIBS persona::closed_loop LABELS vulkan)
endif()

# Lip-sync articulation on the reference head (CPU).
if(TARGET persona_lip_sync)
  persona_add_test(lip_sync_test SOURCES lip_sync_test.cpp LIBS persona::lip_sync persona::animation persona::synth
                   LABELS cpu)
  add_dependencies(lip_sync_test persona_reference_head_assets)
endif()

# The same mouth against real talking faces (../shared/data/grid-dev; skipped without it).
if(TARGET persona_lip_sync_real)
  persona_add_test(lip_sync_real_test SOURCES lip_sync_real_test.cpp LIBS persona::lip_sync_real LABELS shared)
  add_dependencies(lip_sync_real_test persona_reference_head_assets)
endif()
