/* A C host with rebar (issue 6): a 30 mm steel bar along z in void, 48 x 48 x 3 cells of
 * 10 mm, translating along the x-y diagonal at 1000 m/s. The host declares the bar with
 * cel_rebar_add_bar, steps to 0.2 ms (20 cells of travel) and reads the particles back with
 * cel_rebar_read: every particle must be where x0 + v t puts it (to 1e-12 m: the round-off of
 * a few hundred steps), and the bar's mass in the cells (volume fraction x material density x
 * cell volume) must equal the particles' mass to 1e-12.
 *
 *   rebar_bar */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "cel3d.h"

#define CHECK(call)                                                            \
  do {                                                                         \
    int32_t st_ = (call);                                                      \
    if (st_ != CEL_OK) {                                                       \
      fprintf(stderr, "%s failed (%d): %s\n", #call, st_, cel_last_error());   \
      return 1;                                                                \
    }                                                                          \
  } while (0)

int main(void) {
  const int n = 48, nz = 3;
  const double h = 0.01, v = 1000.0 / sqrt(2.0), t_end = 2.0e-4;
  cel_config cfg = {sizeof(cel_config), 1, 0};
  cel_sim *sim = NULL;
  CHECK(cel_sim_create(&cfg, &sim));
  CHECK(cel_grid_set_uniform(sim, 0, 0.0, n * h, n));
  CHECK(cel_grid_set_uniform(sim, 1, 0.0, n * h, n));
  CHECK(cel_grid_set_uniform(sim, 2, 0.0, nz * h, nz));
  for (int axis = 0; axis < 2; axis++)
    for (int side = 0; side < 2; side++) CHECK(cel_boundary_set(sim, axis, side, "outflow"));
  int32_t vac = -1, steel = -1;
  CHECK(cel_material_add_void(sim, "vacuum", &vac));
  CHECK(cel_material_add_preset(sim, "rebar-steel", "steel", &steel));
  double vel[3] = {v, v, 0.0};
  CHECK(cel_region_fill_all(sim, vac, 1.0, 0.0, vel));
  double a[3] = {0.07, 0.07, 0.0}, b[3] = {0.07, 0.07, nz * h};
  CHECK(cel_rebar_add_bar(sim, steel, a, b, 0.03, 7));
  CHECK(cel_sim_initialize(sim));

  int64_t np = 0;
  CHECK(cel_rebar_count(sim, &np));
  double *x0 = malloc(sizeof(double) * np), *y0 = malloc(sizeof(double) * np);
  double *x = malloc(sizeof(double) * np), *y = malloc(sizeof(double) * np), *m = malloc(sizeof(double) * np);
  CHECK(cel_rebar_read(sim, "x", x0, np));
  CHECK(cel_rebar_read(sim, "y", y0, np));
  CHECK(cel_sim_advance_to(sim, t_end, NULL, NULL));
  double t = 0.0;
  int64_t cycles = 0;
  CHECK(cel_sim_time(sim, &t));
  CHECK(cel_sim_cycle(sim, &cycles));
  CHECK(cel_rebar_read(sim, "x", x, np));
  CHECK(cel_rebar_read(sim, "y", y, np));
  CHECK(cel_rebar_read(sim, "mass", m, np));
  double worst = 0.0, mass = 0.0;
  for (int64_t i = 0; i < np; i++) {
    worst = fmax(worst, fmax(fabs(x[i] - x0[i] - v * t), fabs(y[i] - y0[i] - v * t)));
    mass += m[i];
  }
  int64_t cells = (int64_t)n * n * nz;
  double *vf = malloc(sizeof(double) * cells), *rho = malloc(sizeof(double) * cells);
  CHECK(cel_field_read(sim, "volume_fraction/steel", vf, cells));
  CHECK(cel_field_read(sim, "material_density/steel", rho, cells));
  double in_cells = 0.0;
  for (int64_t c = 0; c < cells; c++) in_cells += vf[c] * rho[c] * h * h * h;
  double mass_err = fabs(in_cells / mass - 1.0);
  printf("%lld particles, %lld cycles, t = %.4e s: worst position error %.3e m, bar mass in the cells %.3e off\n",
         (long long)np, (long long)cycles, t, worst, mass_err);
  int ok = worst < 1e-12 && mass_err < 1e-12 && np > 0;
  free(x0); free(y0); free(x); free(y); free(m); free(vf); free(rho);
  cel_sim_destroy(&sim);
  printf(ok ? "PASS\n" : "FAIL\n");
  return ok ? 0 : 1;
}
