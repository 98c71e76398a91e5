/* Sod shock tube through the cel3d C API, along x, y or z (argv[1], default x), with N cells
 * (argv[2], default 100). Checks its own L1 density error against the exact Riemann solution
 * (cel_verify_riemann_density) and mass conservation; exit 0 on pass.
 *
 * Acceptance (issue 2): L1 <= 0.0075 at 100 cells, <= 0.0042 at 200; mass to 1e-12 relative. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cel3d.h"

#define CHECK(call)                                                                 \
  do {                                                                              \
    int32_t st_ = (call);                                                           \
    if (st_ != CEL_OK) {                                                            \
      fprintf(stderr, "%s failed (%d): %s\n", #call, st_, cel_last_error());        \
      cel_sim_destroy(&sim);                                                        \
      return 1;                                                                     \
    }                                                                               \
  } while (0)

static int32_t report(double time, int64_t cycle, void *user) {
  (void)user;
  if (cycle % 50 == 0) printf("  cycle %lld  t = %.4f\n", (long long)cycle, time);
  return 0; /* keep going */
}

int main(int argc, char **argv) {
  int axis = 0;
  if (argc > 1) axis = argv[1][0] - 'x';
  int64_t n = argc > 2 ? atoll(argv[2]) : 100;
  if (axis < 0 || axis > 2 || n < 10) {
    fprintf(stderr, "usage: sod [x|y|z] [cells >= 10]\n");
    return 2;
  }
  const double gamma = 1.4, h = 1.0 / (double)n;
  cel_sim *sim = NULL;
  cel_config cfg = {sizeof(cel_config), 1, 0};
  CHECK(cel_sim_create(&cfg, &sim));
  for (int d = 0; d < 3; ++d) {
    if (d == axis) CHECK(cel_grid_set_uniform(sim, d, 0.0, 1.0, n));
    else CHECK(cel_grid_set_uniform(sim, d, 0.0, h, 1));
  }
  int32_t gas;
  CHECK(cel_material_add_ideal_gas(sim, "gas", gamma, &gas));
  /* right state everywhere, then the left half: sie = p / ((gamma - 1) rho) */
  CHECK(cel_region_fill_all(sim, gas, 0.125, 0.1 / ((gamma - 1.0) * 0.125), NULL));
  double lo[3] = {0.0, 0.0, 0.0}, hi[3] = {h, h, h};
  hi[axis] = 0.5;
  CHECK(cel_region_fill_box(sim, gas, lo, hi, 1.0, 1.0 / ((gamma - 1.0) * 1.0), NULL));
  CHECK(cel_sim_initialize(sim));
  cel_summary s0 = {.struct_size = sizeof(cel_summary)}, s1 = {.struct_size = sizeof(cel_summary)};
  CHECK(cel_sim_summary(sim, &s0));
  CHECK(cel_sim_advance_to(sim, 0.2, report, NULL));
  CHECK(cel_sim_summary(sim, &s1));

  int64_t shape[3];
  CHECK(cel_field_shape(sim, "density", shape));
  int64_t len = shape[0] * shape[1] * shape[2];
  double *rho = malloc(sizeof(double) * (size_t)len);
  double *exact = malloc(sizeof(double) * (size_t)n);
  CHECK(cel_field_read(sim, "density", rho, len));
  double left[3] = {1.0, 0.0, 1.0}, right[3] = {0.125, 0.0, 0.1};
  CHECK(cel_verify_riemann_density(gamma, left, right, 0.5, 0.2, 0.0, 1.0, n, exact));
  double l1 = 0.0;
  for (int64_t i = 0; i < n; ++i) l1 += fabs(rho[i] - exact[i]); /* x fastest: 1D either way */
  l1 /= (double)n;
  double dmass = fabs(s1.mass - s0.mass) / s0.mass;
  double limit = n >= 200 ? 0.0042 : 0.0075;
  printf("sod along %c, %lld cells, %lld cycles: L1 density error %.5f (limit %.4f), mass error %.2e, energy error %.2e\n",
         'x' + axis, (long long)n, (long long)s1.cycle, l1, limit, dmass, s1.energy_error);
  if (argc > 3) CHECK(cel_output_write(sim, argv[3]));
  free(rho);
  free(exact);
  cel_sim_destroy(&sim);
  if (sim != NULL) return 1; /* destroy must clear the pointer */
  return (l1 <= limit && dmass <= 1e-12) ? 0 : 1;
}
