# cli: the `persona` command-line tool (subcommands: render, align, animate, demo, ...).
add_subdirectory(cli)
