# cli: the `persona` command-line tool (subcommands: render, align, animate, demo, ...).
add_subdirectory(cli)
# viewer: the runtime in a GLFW window with Dear ImGui controls (tests run it under Xvfb).
add_subdirectory(viewer)
