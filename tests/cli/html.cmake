# HTML player pages from `mib convert` and `mib generate --html`. tests/browser checks the page in
# a browser; these check the commands. Outputs land in the CLI tests' working directory.
set(html_small "$MIB_SOURCE_DIR/tests/data/bvh/convert_small.bvh")

mib_add_cli_test(html_convert_small EXIT 0 OUTPUT "wrote html_small.html: 5 frames at 30 fps, 7 joints"
                 ARGS convert ${html_small} -o html_small.html)
mib_add_cli_test(html_convert_walk_mirrored EXIT 0 OUTPUT "wrote html_walk.html: 60 frames at 30 fps"
                 ARGS convert $MIB_SOURCE_DIR/examples/walk_normal.bvh -o html_walk.html --mirror)
mib_add_cli_test(html_convert_resampled EXIT 0 OUTPUT "wrote html_60fps.html: [0-9]+ frames at 60 fps"
                 ARGS convert ${html_small} -o html_60fps.html --fps 60 --scale 0.01)
mib_add_cli_test(html_convert_help EXIT 0 OUTPUT "\\.html"
                 ARGS convert --help)
mib_add_cli_test(html_convert_missing_folder EXIT 1 OUTPUT "cannot write html_missing/out.html"
                 ARGS convert ${html_small} -o html_missing/out.html)
mib_add_cli_test(html_generate_help EXIT 0 OUTPUT "--html"
                 ARGS generate --help)
mib_add_cli_test(html_generate_wrong_extension EXIT 1 OUTPUT "out.htm: --html must name a .html file"
                 ARGS generate --model html_missing.mib --from a.bvh:1 --to b.bvh:2 --frames 5
                      -o html_out.bvh --html out.htm)
