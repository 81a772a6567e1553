# The closed-loop benchmark on a short clip (renders on lavapipe, label vulkan).
if(NOT TARGET persona_closed_loop)
  return()
endif()
persona_add_test(closed_loop_test SOURCES closed_loop_test.cpp LIBS persona::closed_loop LABELS vulkan)
