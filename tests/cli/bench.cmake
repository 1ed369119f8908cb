# `mib bench`: a short run on the random paper-size model (no model file needed) and its errors.
mib_add_cli_test(bench_paper_size EXIT 0
  OUTPUT "^best: step p50 [0-9.]+ ms \\(.*\\); characters at 30 Hz: [0-9]+ \\("
  ARGS bench --paper-size --seconds 0.2 --characters 4)
mib_add_cli_test(bench_needs_a_model EXIT 1
  OUTPUT "^mib: error: bench: give --model M or --paper-size$"
  ARGS bench)
mib_add_cli_test(bench_missing_model EXIT 1
  OUTPUT "^mib: error: .*no_such_model\\.mib"
  ARGS bench --model no_such_model.mib)
