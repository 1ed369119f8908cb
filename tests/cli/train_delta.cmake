# `mib train-delta` and `mib eval --delta-model`: a tiny training on the committed walker, resuming,
# scoring the model it wrote, and the user errors (exit 1 with a message).
if(NOT MIB_BUILD_TRAINING)
  return()
endif()
set(walker "$MIB_SOURCE_DIR/tests/data/eval/walker.bvh")
set(tiny_delta --steps 20 --batch 8 --hidden 16 --control-points 4
    --validate-every 10 --validation-windows 16 --threads 1 -q)

mib_add_cli_test(train_delta_help EXIT 0 OUTPUT "Examples?" ARGS train-delta --help)
mib_add_cli_test(train_delta_walker EXIT 0
  OUTPUT "^mib: trained 20 steps; best validation loss [0-9.]+; model cli_delta\\.mibdelta, log cli_delta\\.mibdelta\\.log$"
  ARGS train-delta --train ${walker} --validation ${walker} --out cli_delta.mibdelta --force
       ${tiny_delta})
mib_add_cli_test(train_delta_resume_when_finished EXIT 0
  OUTPUT "cli_delta\\.mibdelta has already trained its 20 steps"
  ARGS train-delta --train ${walker} --validation ${walker} --out cli_delta.mibdelta --resume
       ${tiny_delta})
mib_add_cli_test(train_delta_resume_other_options EXIT 1
  OUTPUT "cli_delta\\.mibdelta\\.ckpt: made with other options"
  ARGS train-delta --train ${walker} --validation ${walker} --out cli_delta.mibdelta --resume
       ${tiny_delta} --seed 9)
mib_add_cli_test(train_delta_refuses_to_overwrite EXIT 1
  OUTPUT "cli_delta\\.mibdelta exists: pass --resume to continue its training, or --force"
  ARGS train-delta --train ${walker} --out cli_delta.mibdelta ${tiny_delta})
# The walker's motion is linear, so interpolation is exact; the model's corrections stay tiny.
mib_add_cli_test(eval_delta_model_walker EXIT 0
  OUTPUT "^  cli_delta \\(residual interpolation\\) +0\\.[0-9]+ +0\\.[0-9]+ +0\\.[0-9]+ +0\\.[0-9]+$"
  ARGS eval -q --train ${walker} --test ${walker} --baseline interp
       --delta-model cli_delta.mibdelta)
set_tests_properties(cli_train_delta_walker PROPERTIES FIXTURES_SETUP delta_trained)
set_tests_properties(cli_train_delta_resume_when_finished cli_train_delta_resume_other_options
                     cli_train_delta_refuses_to_overwrite cli_eval_delta_model_walker
                     PROPERTIES FIXTURES_REQUIRED delta_trained)
# The refused runs must not race the ones that read the checkpoint.
set_tests_properties(cli_train_delta_resume_when_finished cli_train_delta_resume_other_options
                     cli_train_delta_refuses_to_overwrite PROPERTIES RESOURCE_LOCK delta_checkpoint)

mib_add_cli_test(train_delta_mirror EXIT 0
  OUTPUT "^mib: 2 training clips, 0 validation clips; [0-9]+ parameters$"
  ARGS train-delta --train ${walker} --mirror --out cli_delta_mirror.mibdelta --force
       ${tiny_delta})
set_tests_properties(cli_train_delta_mirror PROPERTIES FIXTURES_SETUP delta_mirror)
mib_add_cli_test(train_delta_mirror_reverse EXIT 0
  OUTPUT "^mib: 4 training clips, 0 validation clips; [0-9]+ parameters$"
  ARGS train-delta --train ${walker} --mirror --reverse --out cli_delta_reverse.mibdelta --force
       ${tiny_delta})
mib_add_cli_test(train_delta_no_window EXIT 1
  OUTPUT "no training clip has the 199 frames a window needs"
  ARGS train-delta --train ${walker} --out cli_delta_long.mibdelta --force
       --lengths 195,200 ${tiny_delta})
mib_add_cli_test(eval_delta_model_missing EXIT 1
  OUTPUT "mib: error: --delta-model none\\.mibdelta: no such file"
  ARGS eval --train ${walker} --test ${walker} --delta-model none.mibdelta)
mib_add_cli_test(eval_delta_model_not_a_model EXIT 1
  OUTPUT "walker\\.bvh: not a mib residual interpolation model"
  ARGS eval --train ${walker} --test ${walker} --delta-model ${walker})

# Regularisation, and the inputs of session 15 (poses, no global positions; both on by default):
# the model they export is scored as any other.
mib_add_cli_test(train_delta_regularised EXIT 0
  OUTPUT "^mib: trained 20 steps; best validation loss [0-9.]+; model cli_delta_reg\\.mibdelta"
  ARGS train-delta --train ${walker} --validation ${walker} --out cli_delta_reg.mibdelta --force
       ${tiny_delta} --dropout 0.1 --input-noise 0.2 --weight-average 0.9 --no-difference-inputs
       --no-global-positions --time-warp 0 --context 10)
mib_add_cli_test(eval_delta_regularised_walker EXIT 0
  OUTPUT "^  cli_delta_reg \\(residual interpolation\\) +0\\.[0-9]+ +0\\.[0-9]+ +0\\.[0-9]+ +0\\.[0-9]+$"
  ARGS eval -q --train ${walker} --test ${walker} --baseline interp
       --delta-model cli_delta_reg.mibdelta)
set_tests_properties(cli_train_delta_regularised PROPERTIES FIXTURES_SETUP delta_regularised)
set_tests_properties(cli_eval_delta_regularised_walker PROPERTIES FIXTURES_REQUIRED delta_regularised)
mib_add_cli_test(train_delta_bad_dropout EXIT 1
  OUTPUT "dropout must be in .0, 1."
  ARGS train-delta --train ${walker} --out cli_delta_bad.mibdelta --force ${tiny_delta}
       --dropout 1.5)

# Ensembles (mib combine-delta) and mirror averaging: two models as one file of float16 weights,
# scored with each window also mirrored.
mib_add_cli_test(combine_delta EXIT 0
  OUTPUT "^cli_delta_ensemble\\.mibdelta: 2 networks, float16 weights, [0-9.]+ MB$"
  ARGS combine-delta cli_delta.mibdelta cli_delta_mirror.mibdelta --half
       --out cli_delta_ensemble.mibdelta --force)
mib_add_cli_test(eval_delta_ensemble_mirrored EXIT 0
  OUTPUT "  cli_delta_ensemble \\(residual interpolation, mirror-averaged\\) +0\\.[0-9]+ +0\\.[0-9]+"
  ARGS eval -q --train ${walker} --test ${walker} --delta-model cli_delta_ensemble.mibdelta
       --delta-mirror-average)
# One model converted to int8 weights (a quarter of the file), still a working model.
mib_add_cli_test(combine_delta_int8 EXIT 0
  OUTPUT "^cli_delta_int8\\.mibdelta: 1 network, int8 weights, [0-9.]+ MB$"
  ARGS combine-delta cli_delta.mibdelta --precision int8 --out cli_delta_int8.mibdelta --force)
mib_add_cli_test(eval_delta_int8 EXIT 0
  OUTPUT "  cli_delta_int8 \\(residual interpolation\\) +0\\.[0-9]+ +0\\.[0-9]+"
  ARGS eval -q --train ${walker} --test ${walker} --delta-model cli_delta_int8.mibdelta)
mib_add_cli_test(combine_delta_half_and_precision EXIT 1
  OUTPUT "--precision excludes --half"
  ARGS combine-delta cli_delta.mibdelta --half --precision int8 --out cli_delta_bad.mibdelta)
mib_add_cli_test(combine_delta_unknown_precision EXIT 1
  OUTPUT "--precision: int4 not in"
  ARGS combine-delta cli_delta.mibdelta --precision int4 --out cli_delta_bad.mibdelta)
set_tests_properties(cli_combine_delta_int8 PROPERTIES FIXTURES_SETUP delta_int8
                     FIXTURES_REQUIRED delta_trained)
set_tests_properties(cli_eval_delta_int8 PROPERTIES FIXTURES_REQUIRED delta_int8)
set_tests_properties(cli_combine_delta_half_and_precision cli_combine_delta_unknown_precision
                     PROPERTIES FIXTURES_REQUIRED delta_trained)
mib_add_cli_test(combine_delta_refuses_to_overwrite EXIT 1
  OUTPUT "cli_delta_ensemble\\.mibdelta exists: pass --force to replace it"
  ARGS combine-delta cli_delta.mibdelta --out cli_delta_ensemble.mibdelta)
mib_add_cli_test(combine_delta_other_windows EXIT 1
  OUTPUT "model 2 reads or writes other windows than model 1.*cli_delta\\.mibdelta, cli_delta_reg\\.mibdelta"
  ARGS combine-delta cli_delta.mibdelta cli_delta_reg.mibdelta --out cli_delta_bad.mibdelta)
mib_add_cli_test(eval_delta_mirror_average_without_model EXIT 1
  OUTPUT "--delta-mirror-average: give the residual interpolation models"
  ARGS eval --train ${walker} --test ${walker} --baseline interp --delta-mirror-average)
set_tests_properties(cli_combine_delta PROPERTIES FIXTURES_SETUP delta_ensemble
                     FIXTURES_REQUIRED "delta_trained;delta_mirror")
set_tests_properties(cli_eval_delta_ensemble_mirrored cli_combine_delta_refuses_to_overwrite
                     PROPERTIES FIXTURES_REQUIRED delta_ensemble)
set_tests_properties(cli_combine_delta_other_windows
                     PROPERTIES FIXTURES_REQUIRED "delta_trained;delta_regularised")
