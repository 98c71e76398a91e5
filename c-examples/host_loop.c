/* A host that owns the time loop (issue 9): it builds the Sod shock tube of
 * scenes/verification/sod.toml call for call, asks cel3d for the stable step, caps it itself
 * (here: never past the end time, as the runner does), steps with cel_sim_step_max and reads
 * the density through a zero-copy view after every step, checking it against the copying read.
 * At the end its totals must equal the last row of the runner's history.csv for the same scene
 * (argument 1: that file) to the 16 significant digits the runner prints: the host's loop and
 * the runner's are the same computation.
 *
 *   host_loop RUNNER_DIR/history.csv */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cel3d.h"

#define CHECK(call)                                                            \
  do {                                                                         \
    int32_t st_ = (call);                                                      \
    if (st_ != CEL_OK) {                                                       \
      fprintf(stderr, "%s failed (%d): %s\n", #call, st_, cel_last_error());   \
      return 1;                                                                \
    }                                                                          \
  } while (0)

static int close_to(const char *what, double host, double runner, double rel) {
  double scale = fabs(runner) > 0 ? fabs(runner) : 1.0;
  if (fabs(host - runner) > rel * scale) {
    fprintf(stderr, "%s: host %.17g vs runner %.17g\n", what, host, runner);
    return 0;
  }
  return 1;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: host_loop RUNNER_DIR/history.csv\n");
    return 2;
  }
  cel_config cfg = {sizeof(cel_config), 1, 0};
  cel_sim *sim = NULL;
  CHECK(cel_sim_create(&cfg, &sim));
  CHECK(cel_grid_set_uniform(sim, 0, 0.0, 1.0, 100));
  CHECK(cel_grid_set_uniform(sim, 1, 0.0, 0.01, 1));
  CHECK(cel_grid_set_uniform(sim, 2, 0.0, 0.01, 1));
  int32_t gas = -1;
  CHECK(cel_material_add_ideal_gas(sim, "gas", 1.4, &gas));
  /* pressures through the EOS, as the scene's `pressure =` keys: e = p / ((gamma - 1) rho) */
  CHECK(cel_region_fill_all(sim, gas, 0.125, 0.1 / (0.4 * 0.125), NULL));
  double lo[3] = {0, 0, 0}, hi[3] = {0.5, 0.01, 0.01};
  CHECK(cel_region_fill_box(sim, gas, lo, hi, 1.0, 1.0 / 0.4, NULL));
  CHECK(cel_sim_initialize(sim));

  const double t_end = 0.2;
  double t = 0.0, buf[100];
  long steps = 0;
  while (t < t_end * (1.0 - 1e-12)) {
    double stable = 0.0, taken = 0.0;
    CHECK(cel_sim_stable_dt(sim, &stable));
    /* the cell that sets it: the tube is 100 x 1 x 1 cells of 5 x 10 x 10 mm, so x limits */
    cel_dt_limit lim;
    lim.struct_size = sizeof lim;
    CHECK(cel_sim_dt_limit(sim, &lim));
    if (lim.axis != 0 || lim.cell[0] < 0 || lim.cell[0] >= 100 || lim.cell[1] != 0 || lim.cell[2] != 0 ||
        lim.material != gas || !(stable <= lim.step * (1.0 + 1e-15))) {
      fprintf(stderr, "step %ld: dt limit cell %lld %lld %lld axis %lld material %lld step %.17g (stable %.17g)\n", steps,
              (long long)lim.cell[0], (long long)lim.cell[1], (long long)lim.cell[2], (long long)lim.axis,
              (long long)lim.material, lim.step, stable);
      return 1;
    }
    double cap = t_end - t; /* the host's own limit */
    CHECK(cel_sim_step_max(sim, cap, &taken));
    if (taken != (stable < cap ? stable : cap)) {
      fprintf(stderr, "step %ld: took %.17g, stable %.17g, cap %.17g\n", steps, taken, stable, cap);
      return 1;
    }
    CHECK(cel_sim_time(sim, &t));
    cel_view v;
    v.struct_size = sizeof v;
    CHECK(cel_field_view(sim, "density", &v));
    CHECK(cel_field_read(sim, "density", buf, 100));
    if (v.shape[0] != 100 || v.shape[1] != 1 || v.shape[2] != 1 || v.location != 0) {
      fprintf(stderr, "view shape %lld %lld %lld\n", (long long)v.shape[0], (long long)v.shape[1], (long long)v.shape[2]);
      return 1;
    }
    for (int i = 0; i < 100; ++i) {
      if (v.data[i * v.strides[0]] != buf[i]) {
        fprintf(stderr, "step %ld cell %d: view %.17g != read %.17g\n", steps, i, v.data[i * v.strides[0]], buf[i]);
        return 1;
      }
    }
    ++steps;
  }
  cel_summary s;
  s.struct_size = sizeof s;
  CHECK(cel_sim_summary(sim, &s));
  cel_sim_destroy(&sim);

  /* last row of the runner's history: time, cycle, dt, mass, kinetic, internal, total */
  FILE *f = fopen(argv[1], "r");
  if (!f) {
    perror(argv[1]);
    return 1;
  }
  char line[4096], last[4096] = "";
  while (fgets(line, sizeof line, f)) strcpy(last, line);
  fclose(f);
  double r[7];
  char *p = last;
  for (int c = 0; c < 7; ++c) {
    r[c] = strtod(p, &p);
    if (*p == ',') ++p;
  }
  int ok = (long long)r[1] == (long long)s.cycle;
  if (!ok) fprintf(stderr, "cycles: host %lld, runner %lld\n", (long long)s.cycle, (long long)r[1]);
  ok &= close_to("time", s.time, r[0], 1e-10);      /* printed with 11 digits */
  ok &= close_to("dt", s.dt, r[2], 1e-10);
  ok &= close_to("mass", s.mass, r[3], 1e-14);      /* printed with 16 digits */
  ok &= close_to("kinetic energy", s.kinetic_energy, r[4], 1e-14);
  ok &= close_to("internal energy", s.internal_energy, r[5], 1e-14);
  ok &= close_to("total energy", s.total_energy, r[6], 1e-14);
  printf("host loop: %ld steps to t = %.6f s, %s the runner (%lld cycles)\n", steps, s.time,
         ok ? "matches" : "DIFFERS FROM", (long long)r[1]);
  return ok ? 0 : 1;
}
