/* mib's C API: in-between keyframes of a character with a trained model from any language that
 * can call C (a game engine's scripting layer, C#, Python's ctypes, Godot's GDExtension).
 *
 * One mib_character owns a loaded model and one character's in-betweening state. Poses cross the
 * API as local joint transforms in the model skeleton's joint order and the clips' length unit
 * (the BVH's, e.g. centimetres): per joint a unit quaternion (w, x, y, z) relative to the parent
 * and a translation relative to the parent (for joints that are not animated, their rest offset;
 * mib_rest_pose gives all of them). Y is up, right-handed, 30 frames per second or whatever the
 * model was trained at (mib_frame_rate).
 *
 * Every function returns MIB_OK (0) or an error code; mib_last_error() then describes the
 * problem (a thread-local string, valid until the next call on the same thread). No function
 * throws, aborts or keeps pointers to caller memory. A character may be used from one thread at
 * a time; different characters from different threads.
 */
#ifndef MIB_MIB_H_
#define MIB_MIB_H_

#ifdef __cplusplus
extern "C" {
#endif

#define MIB_OK 0
#define MIB_ERROR_ARGUMENT 1 /* a null pointer, a count or index out of range */
#define MIB_ERROR_FILE 2     /* the model file is missing, malformed or corrupt */
#define MIB_ERROR_STATE 3    /* e.g. stepping before mib_start or without a target */

typedef struct mib_character mib_character;

/* Loads `model_path` (a .mib file from `mib train`) into a new character. */
int mib_create(const char* model_path, mib_character** out);
void mib_destroy(mib_character* character);
const char* mib_last_error(void);

int mib_joint_count(const mib_character* character);
const char* mib_joint_name(const mib_character* character, int joint);
int mib_joint_parent(const mib_character* character, int joint); /* -1 for the root */
double mib_frame_rate(const mib_character* character);
/* Metres per length unit of the poses (0.01 for centimetres). */
double mib_unit_scale(const mib_character* character);
int mib_style_count(const mib_character* character);
const char* mib_style_name(const mib_character* character, int style);

/* The skeleton's rest pose: joints x 4 rotation floats (identity) and joints x 3 translations
 * (the rest offsets). */
int mib_rest_pose(const mib_character* character, float* rotations, float* translations);

/* Starts from `frames` consecutive context poses (oldest first; the last is "now"; at least 1).
 * rotations: frames x joints x 4 floats (w, x, y, z); translations: frames x joints x 3. */
int mib_start(mib_character* character, const float* rotations, const float* translations,
              int frames);

/* The keyframe to reach `frames_ahead` (>= 1) frames from now: one pose (joints x 4 rotation
 * floats, joints x 3 translation floats), with optional style weights (`style` may be null;
 * else mib_style_count floats). */
int mib_set_target(mib_character* character, const float* rotations, const float* translations,
                   int frames_ahead, const float* style);

/* Partial keyframes: the paper's end-effector constraints. The end effectors are the joints a
 * keyframe can place on their own (the model's hands and feet); index 0 <= i < count. */
int mib_effector_count(const mib_character* character);
int mib_effector_joint(const mib_character* character, int index); /* a joint, -1 out of range */

/* Like mib_set_target, but only the `pinned_count` joints in `pinned_joints` must be met at the
 * key: the model's root bone (the hips, in position and rotation; the body moves with it) and end
 * effectors (in position and rotation). The rest of the pose guides the model and is otherwise
 * free. `pinned_joints` may be null when `pinned_count` is 0 (nothing pinned; add targets with
 * mib_set_effector_target). */
int mib_set_partial_target(mib_character* character, const float* rotations,
                           const float* translations, const int* pinned_joints, int pinned_count,
                           int frames_ahead, const float* style);

/* Adds an end-effector target to the keyframe ahead (set by mib_set_target or
 * mib_set_partial_target; replaces an earlier target of the same joint): `joint`, one of the end
 * effectors, reaches world position `position` (x, y, z in clip units, as mib_get_positions) at
 * the key, by inverse kinematics on its limb blended in before the key; it keeps its rotation.
 * MIB_ERROR_ARGUMENT when the joint is not an end effector, the position is not finite or out of
 * reach of the limb in the key pose; MIB_ERROR_STATE without a keyframe ahead. */
int mib_set_effector_target(mib_character* character, int joint, const float* position);

/* At the last keyframe reached, before the correction onto it: the mean position (clip units) and
 * rotation (radians) error of its pinned joints, and the mean distance of its effectors to their
 * targets (clip units; 0 without effectors). Any pointer may be null. */
int mib_last_reach_error(const mib_character* character, double* position, double* rotation,
                         double* effector);

/* Advances one frame. */
int mib_step(mib_character* character);
/* Frames left until the keyframe (0 when it was reached). */
int mib_frames_to_target(const mib_character* character);
/* Steps since mib_start on which the model diverged (an output no character could take, replaced
 * by the last sane one); 0 for a healthy model. */
int mib_diverged_frames(const mib_character* character);

/* The current pose: joints x 4 rotation floats and joints x 3 translation floats. */
int mib_get_pose(const mib_character* character, float* rotations, float* translations);
/* World positions of every joint (joints x 3 floats, clip units). */
int mib_get_positions(const mib_character* character, float* positions);

#ifdef __cplusplus
}
#endif

#endif /* MIB_MIB_H_ */
