/* A minimal C host of mib's runtime: load a model, stand the character in its rest pose, ask it
 * to walk 2 m forward in 1.5 s, step to the keyframe and print where its root joint goes.
 *
 *   inbetween MODEL.mib
 *
 * Exits 0 when the keyframe was reached and every pose was finite. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "mib/mib.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s MODEL.mib\n", argv[0]);
    return 2;
  }
  mib_character* character = NULL;
  if (mib_create(argv[1], &character) != MIB_OK) {
    fprintf(stderr, "error: %s\n", mib_last_error());
    return 1;
  }
  const int joints = mib_joint_count(character);
  const int context_frames = 10;
  float* rotations = malloc(sizeof(float) * 4 * joints * context_frames);
  float* translations = malloc(sizeof(float) * 3 * joints * context_frames);
  float* positions = malloc(sizeof(float) * 3 * joints);
  int status = 1;
  if (!rotations || !translations || !positions) goto done;

  /* The context: the rest pose, standing still. */
  for (int f = 0; f < context_frames; ++f) {
    mib_rest_pose(character, rotations + 4 * joints * f, translations + 3 * joints * f);
  }
  if (mib_start(character, rotations, translations, context_frames) != MIB_OK) goto fail;

  /* The keyframe: the same pose 2 m further along +Z, 1.5 s from now. */
  const double frames = 1.5 * mib_frame_rate(character);
  translations[2] += (float)(2.0 / mib_unit_scale(character));
  if (mib_set_target(character, rotations, translations, (int)frames, NULL) != MIB_OK) goto fail;

  printf("%d joints, root joint %s, %g fps\n", joints, mib_joint_name(character, 0),
         mib_frame_rate(character));
  while (mib_frames_to_target(character) > 0) {
    if (mib_step(character) != MIB_OK) goto fail;
    if (mib_get_positions(character, positions) != MIB_OK) goto fail;
    for (int i = 0; i < 3 * joints; ++i) {
      if (!isfinite(positions[i])) {
        fprintf(stderr, "error: a position is not finite\n");
        goto done;
      }
    }
    const int left = mib_frames_to_target(character);
    if (left % 15 == 0) {
      printf("frames left %2d: root joint at (%.1f, %.1f, %.1f)\n", left, positions[0],
             positions[1], positions[2]);
    }
  }
  printf("keyframe reached\n");
  status = 0;
  goto done;
fail:
  fprintf(stderr, "error: %s\n", mib_last_error());
done:
  free(rotations);
  free(translations);
  free(positions);
  mib_destroy(character);
  return status;
}
