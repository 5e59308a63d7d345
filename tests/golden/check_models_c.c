/* Field-by-field comparison of the project's models with Gymnasium's under the
 * system MuJoCo (Debian's libmujoco 2.2.2, the library the Rust crates link).
 * check_models.py does the same (and more) with the Python mujoco 2.3.1 wheel;
 * this program shows that the result carries over to the C library in use.
 *
 * Every int size (MJMODEL_INTS), every array (MJMODEL_POINTERS) and every
 * option field (MJOPTION_SCALARS, MJOPTION_VECTORS) of mjModel is compared
 * bytewise. mjVisual and mjStatistic are compared with memcmp: they contain
 * only floats and ints.
 *
 * Build and run (from the repository root):
 *   cc -O1 -o /tmp/check_models_c tests/golden/check_models_c.c -lmujoco
 *   /tmp/check_models_c <reference dir> assets
 * Exit status 0 when all eleven pairs have no difference.
 */
#include <mujoco/mujoco.h>
#include <mujoco/mjxmacro.h>
#include <stdio.h>
#include <string.h>

/* {project model (assets/<name>.xml), Gymnasium's file name}: three of the eleven differ. */
static const char *TASKS[][2] = {
    {"swimmer", "swimmer"},
    {"reacher", "reacher"},
    {"hopper", "hopper"},
    {"walker2d", "walker2d"},
    {"ant", "ant"},
    {"humanoid", "humanoid"},
    {"halfcheetah", "half_cheetah"},
    {"invertedpendulum", "inverted_pendulum"},
    {"inverteddoublependulum", "inverted_double_pendulum"},
    {"pusher", "pusher"},
    {"humanoidstandup", "humanoidstandup"},
};

static mjModel *load(const char *path) {
  char error[1000] = "";
  mjModel *model = mj_loadXML(path, NULL, error, sizeof(error));
  if (!model) fprintf(stderr, "%s: %s\n", path, error);
  return model;
}

/* Returns the number of differing fields, printing each. */
static int compare(const mjModel *a, const mjModel *b, int *n_fields) {
  int differences = 0;
  *n_fields = 0;
#define X(name)                                                   \
  ++*n_fields;                                                    \
  if (a->name != b->name) {                                       \
    printf("    size %s: %d vs %d\n", #name, a->name, b->name);  \
    differences++;                                                \
  }
  MJMODEL_INTS
#undef X
  if (differences) return differences; /* array lengths differ: stop here */

  {
    MJMODEL_POINTERS_PREAMBLE(a)
#define X(type, name, nr, nc)                                                   \
  ++*n_fields;                                                                  \
  if (memcmp(a->name, b->name, sizeof(type) * (size_t)(a->nr) * (size_t)(nc))) { \
    printf("    array %s differs\n", #name);                                   \
    differences++;                                                              \
  }
    MJMODEL_POINTERS
#undef X
  }

#define X(type, name)                               \
  ++*n_fields;                                      \
  if (memcmp(&a->opt.name, &b->opt.name, sizeof(type))) { \
    printf("    opt.%s differs\n", #name);          \
    differences++;                                  \
  }
  MJOPTION_SCALARS
#undef X
#define X(name, size)                                           \
  ++*n_fields;                                                  \
  if (memcmp(a->opt.name, b->opt.name, sizeof(mjtNum) * (size))) { \
    printf("    opt.%s differs\n", #name);                      \
    differences++;                                              \
  }
  MJOPTION_VECTORS
#undef X
  *n_fields += 2;
  if (memcmp(&a->vis, &b->vis, sizeof(mjVisual))) {
    printf("    vis differs\n");
    differences++;
  }
  if (memcmp(&a->stat, &b->stat, sizeof(mjStatistic))) {
    printf("    stat differs\n");
    differences++;
  }
  return differences;
}

int main(int argc, char **argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: %s <reference dir> <assets dir>\n", argv[0]);
    return 2;
  }
  printf("MuJoCo %d\n", mj_version());
  int failures = 0;
  for (size_t i = 0; i < sizeof(TASKS) / sizeof(TASKS[0]); i++) {
    char ref_path[4096], our_path[4096];
    snprintf(ref_path, sizeof(ref_path), "%s/%s.xml", argv[1], TASKS[i][1]);
    snprintf(our_path, sizeof(our_path), "%s/%s.xml", argv[2], TASKS[i][0]);
    mjModel *ref = load(ref_path), *ours = load(our_path);
    if (!ref || !ours) {
      failures++;
    } else {
      int n_fields = 0;
      int differences = compare(ref, ours, &n_fields);
      printf("[%s] %d mjModel fields compared: %d differences\n", TASKS[i][0], n_fields, differences);
      failures += differences;
    }
    if (ref) mj_deleteModel(ref);
    if (ours) mj_deleteModel(ours);
  }
  return failures == 0 ? 0 : 1;
}
