/* Hostile input through the cel3d C API: NULL handles and buffers, wrong lengths, NaN, negative
 * and zero parameters, unknown ids and names, calls in the wrong order. Every call must return
 * a negative status with a message naming the argument or the expected call; nothing may crash
 * (the ctest also runs this program under valgrind when it is installed). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cel3d.h"

static int failures = 0;

/* expect status `want` (exact code) and a last-error message containing `needle` */
static void expect(const char *what, int32_t got, int32_t want, const char *needle) {
  const char *msg = cel_last_error();
  int ok = got == want && (needle == NULL || strstr(msg, needle) != NULL);
  printf("%-4s %-58s -> %3d %s\n", ok ? "ok" : "FAIL", what, got, msg);
  if (!ok) {
    printf("     expected status %d and a message containing '%s'\n", want, needle ? needle : "");
    ++failures;
  }
}

int main(void) {
  double v3[3] = {0, 0, 0}, lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1}, buf[8];
  int32_t id = -1;
  cel_sim *sim = NULL;

  /* creation */
  expect("create with NULL out", cel_sim_create(NULL, NULL), CEL_ERR_NULL, "out_sim");
  cel_config bad = {sizeof(cel_config), -3, 0};
  expect("create with negative threads", cel_sim_create(&bad, &sim), CEL_ERR_ARG, "threads");
  if (sim != NULL) { printf("FAIL out_sim not NULL after failure\n"); ++failures; }
  cel_config tiny = {2, 0, 0};
  expect("create with struct_size 2", cel_sim_create(&tiny, &sim), CEL_ERR_ARG, "struct_size");

  /* NULL handle everywhere */
  expect("grid on NULL handle", cel_grid_set_uniform(NULL, 0, 0, 1, 4), CEL_ERR_NULL, "sim");
  expect("step on NULL handle", cel_sim_step(NULL, NULL), CEL_ERR_NULL, "sim");
  expect("field_read on NULL handle", cel_field_read(NULL, "density", buf, 8), CEL_ERR_NULL, "sim");
  expect("initialize on NULL handle", cel_sim_initialize(NULL), CEL_ERR_NULL, "sim");
  cel_sim_destroy(NULL);           /* no-op */
  cel_sim_destroy(&sim);           /* *sim == NULL: no-op */

  cel_config cfg = {sizeof(cel_config), 1, 0};
  if (cel_sim_create(&cfg, &sim) != CEL_OK) { printf("FAIL create: %s\n", cel_last_error()); return 1; }

  /* wrong order: stepping and reading before initialize */
  expect("step before initialize", cel_sim_step(sim, NULL), CEL_ERR_WRONG_STATE, "cel_sim_initialize");
  expect("field_read before initialize", cel_field_read(sim, "density", buf, 8), CEL_ERR_WRONG_STATE, "cel_sim_initialize");
  expect("initialize without grid", cel_sim_initialize(sim), CEL_ERR_WRONG_STATE, "axis");

  /* grid arguments */
  expect("grid axis 3", cel_grid_set_uniform(sim, 3, 0, 1, 4), CEL_ERR_ARG, "axis");
  expect("grid zero cells", cel_grid_set_uniform(sim, 0, 0, 1, 0), CEL_ERR_ARG, "cells");
  expect("grid negative cells", cel_grid_set_uniform(sim, 0, 0, 1, -5), CEL_ERR_ARG, "cells");
  expect("grid NaN bound", cel_grid_set_uniform(sim, 0, NAN, 1, 4), CEL_ERR_ARG, "axis bounds");
  expect("grid hi < lo", cel_grid_set_uniform(sim, 0, 1, 0, 4), CEL_ERR_ARG, "axis bounds");
  expect("grid nodes NULL", cel_grid_set_nodes(sim, 0, NULL, 5), CEL_ERR_NULL, "nodes");
  double nodes[3] = {0.0, 0.5, 0.4};
  expect("grid nodes decreasing", cel_grid_set_nodes(sim, 0, nodes, 3), CEL_ERR_ARG, "increasing");
  double seg[4] = {0.0, 1.0, -0.1, 0.1};
  expect("graded negative size", cel_grid_set_graded(sim, 0, seg, 1), CEL_ERR_ARG, "segment");
  expect("boundary unknown kind", cel_boundary_set(sim, 0, 0, "sticky"), CEL_ERR_UNKNOWN, "sticky");
  expect("boundary side 2", cel_boundary_set(sim, 0, 2, "outflow"), CEL_ERR_ARG, "side");
  expect("boundary NULL kind", cel_boundary_set(sim, 0, 0, NULL), CEL_ERR_NULL, "kind");

  /* materials */
  expect("gas NULL name", cel_material_add_ideal_gas(sim, NULL, 1.4, &id), CEL_ERR_NULL, "name");
  expect("gas NaN gamma", cel_material_add_ideal_gas(sim, "air", NAN, &id), CEL_ERR_ARG, "gamma");
  expect("gas gamma 1", cel_material_add_ideal_gas(sim, "air", 1.0, &id), CEL_ERR_ARG, "gamma");
  expect("gas NULL id", cel_material_add_ideal_gas(sim, "air", 1.4, NULL), CEL_ERR_NULL, "id");
  expect("gas bad name", cel_material_add_ideal_gas(sim, "a b", 1.4, &id), CEL_ERR_ARG, "name");
  expect("gas ok", cel_material_add_ideal_gas(sim, "air", 1.4, &id), CEL_OK, NULL);
  expect("gas duplicate name", cel_material_add_ideal_gas(sim, "air", 1.4, &id), CEL_ERR_ARG, "already");
  expect("priority unknown id", cel_material_set_priority(sim, 7, 1), CEL_ERR_UNKNOWN, "material");
  int32_t steel = -1;
  expect("mie_gruneisen NaN c0", cel_material_add_mie_gruneisen(sim, "s", 7860, NAN, 2.0, 0.4, 1.3, 0, 0, &steel), CEL_ERR_ARG, "c0");
  expect("mie_gruneisen zero rho0", cel_material_add_mie_gruneisen(sim, "s", 0.0, 4600, 2.0, 0.4, 1.3, 0, 0, &steel), CEL_ERR_ARG, "rho0");
  expect("preset unknown", cel_material_add_preset(sim, "unobtainium", "u", &steel), CEL_ERR_UNKNOWN, "unobtainium");
  expect("preset NULL name", cel_material_add_preset(sim, "rebar-steel", NULL, &steel), CEL_ERR_NULL, "name");
  expect("strength on a gas", cel_material_set_elastic_plastic(sim, id, 80e9, 400e6), CEL_ERR_ARG, "not a solid");
  expect("preset ok", cel_material_add_preset(sim, "rebar-steel", "bar", &steel), CEL_OK, NULL);
  expect("epp negative yield", cel_material_set_elastic_plastic(sim, steel, 80e9, -1.0), CEL_ERR_ARG, "yield_stress");
  expect("jc melt below room", cel_material_set_johnson_cook(sim, steel, 80e9, 1e8, 1e8, 0.3, 0.01, 1.0, 1.0, 300, 200, 460), CEL_ERR_ARG, "melt_temperature");
  expect("jc unknown id", cel_material_set_johnson_cook(sim, 99, 80e9, 1e8, 1e8, 0.3, 0.01, 1.0, 1.0, 300, 1800, 460), CEL_ERR_UNKNOWN, "material");
  /* HJC concrete: parameter array from a preset, then ill-posed edits */
  double hjc[CEL_HJC_PARAMETERS];
  expect("hjc preset unknown", cel_hjc_preset_parameters("hjc-99mpa", hjc, CEL_HJC_PARAMETERS), CEL_ERR_UNKNOWN, "hjc-99mpa");
  expect("hjc preset not hjc", cel_hjc_preset_parameters("air", hjc, CEL_HJC_PARAMETERS), CEL_ERR_ARG, "not an HJC preset");
  expect("hjc preset NULL out", cel_hjc_preset_parameters("hjc-48mpa", NULL, CEL_HJC_PARAMETERS), CEL_ERR_NULL, "params");
  expect("hjc preset wrong count", cel_hjc_preset_parameters("hjc-48mpa", hjc, 19), CEL_ERR_SIZE, "20 parameters");
  expect("hjc preset", cel_hjc_preset_parameters("hjc-48mpa", hjc, CEL_HJC_PARAMETERS), CEL_OK, NULL);
  int32_t conc = -1;
  expect("hjc NULL params", cel_material_add_hjc(sim, "c1", NULL, CEL_HJC_PARAMETERS, &conc), CEL_ERR_NULL, "params");
  expect("hjc wrong count", cel_material_add_hjc(sim, "c1", hjc, 3, &conc), CEL_ERR_SIZE, "count");
  double saved = hjc[12]; /* mu_crush */
  hjc[12] = 0.0;
  expect("hjc mu_crush 0", cel_material_add_hjc(sim, "c1", hjc, CEL_HJC_PARAMETERS, &conc), CEL_ERR_ARG, "mu_crush");
  hjc[12] = saved;
  saved = hjc[14]; /* mu_lock */
  hjc[14] = 0.0005;
  expect("hjc mu_lock <= mu_crush", cel_material_add_hjc(sim, "c1", hjc, CEL_HJC_PARAMETERS, &conc), CEL_ERR_ARG, "mu_lock");
  hjc[14] = saved;
  saved = hjc[6]; /* fc */
  hjc[6] = NAN;
  expect("hjc NaN fc", cel_material_add_hjc(sim, "c1", hjc, CEL_HJC_PARAMETERS, &conc), CEL_ERR_ARG, "fc");
  hjc[6] = saved;
  expect("hjc valid", cel_material_add_hjc(sim, "c1", hjc, CEL_HJC_PARAMETERS, &conc), CEL_OK, NULL);
  expect("strength on hjc", cel_material_set_elastic_plastic(sim, conc, 80e9, 400e6), CEL_ERR_ARG, "HJC");
  /* rigid projectile */
  double tip[3] = {0, 0, 0}, ax[3] = {0, 0, 1}, vel[3] = {0, 0, 300};
  expect("projectile friction before set", cel_projectile_set_friction(sim, 0.1), CEL_ERR_WRONG_STATE, "cel_projectile_set");
  expect("projectile NULL nose", cel_projectile_set(sim, NULL, 3.0, 0.0762, 0.53, 13.0, tip, ax, vel), CEL_ERR_NULL, "nose");
  expect("projectile unknown nose", cel_projectile_set(sim, "conical", 3.0, 0.0762, 0.53, 13.0, tip, ax, vel), CEL_ERR_UNKNOWN, "conical");
  expect("projectile negative mass", cel_projectile_set(sim, "ogive", 3.0, 0.0762, 0.53, -1.0, tip, ax, vel), CEL_ERR_ARG, "mass");
  expect("projectile CRH below 1/2", cel_projectile_set(sim, "ogive", 0.3, 0.0762, 0.53, 13.0, tip, ax, vel), CEL_ERR_ARG, "crh");
  expect("projectile shorter than nose", cel_projectile_set(sim, "ogive", 3.0, 0.0762, 0.05, 13.0, tip, ax, vel), CEL_ERR_ARG, "length");
  expect("projectile zero axis", cel_projectile_set(sim, "ogive", 3.0, 0.0762, 0.53, 13.0, tip, v3, vel), CEL_ERR_ARG, "axis");
  expect("projectile NULL velocity", cel_projectile_set(sim, "ogive", 3.0, 0.0762, 0.53, 13.0, tip, ax, NULL), CEL_ERR_NULL, "velocity");
  cel_projectile_state pst;
  pst.struct_size = sizeof pst;
  expect("projectile state before initialize", cel_projectile_get_state(sim, &pst), CEL_ERR_WRONG_STATE, "cel_sim_initialize");
  expect("boundary wall ok", cel_boundary_set(sim, 2, 0, "wall"), CEL_OK, NULL);

  /* regions */
  expect("fill unknown material", cel_region_fill_all(sim, 9, 1.0, 1.0, NULL), CEL_ERR_UNKNOWN, "material");
  expect("fill negative material", cel_region_fill_all(sim, -1, 1.0, 1.0, NULL), CEL_ERR_UNKNOWN, "material");
  expect("fill zero density", cel_region_fill_all(sim, 0, 0.0, 1.0, NULL), CEL_ERR_ARG, "density");
  expect("fill NaN density", cel_region_fill_all(sim, 0, NAN, 1.0, NULL), CEL_ERR_ARG, "density");
  expect("fill negative energy", cel_region_fill_all(sim, 0, 1.0, -1.0, NULL), CEL_ERR_ARG, "sie");
  double vnan[3] = {0, NAN, 0};
  expect("fill NaN velocity", cel_region_fill_all(sim, 0, 1.0, 1.0, vnan), CEL_ERR_ARG, "velocity");
  expect("box NULL lo", cel_region_fill_box(sim, 0, NULL, hi, 1.0, 1.0, v3), CEL_ERR_NULL, "lo");
  expect("box empty", cel_region_fill_box(sim, 0, hi, lo, 1.0, 1.0, v3), CEL_ERR_ARG, "hi");
  expect("sphere negative radius", cel_region_fill_sphere(sim, 0, lo, -1.0, 1.0, 1.0, v3), CEL_ERR_ARG, "radius");
  expect("cylinder zero axis", cel_region_fill_cylinder(sim, 0, lo, v3, 1.0, 1.0, 1.0, v3), CEL_ERR_ARG, "axis");
  expect("fractions before grid", cel_region_fill_fractions(sim, 0, buf, 8, 1.0, 1.0, v3), CEL_ERR_WRONG_STATE, "axes");
  expect("deposit zero energy", cel_region_deposit_energy(sim, lo, 0.0, 0.0), CEL_ERR_ARG, "energy");
  expect("control unknown", cel_sim_set_control(sim, "warp", 1.0), CEL_ERR_UNKNOWN, "warp");
  expect("control cfl 2", cel_sim_set_control(sim, "cfl", 2.0), CEL_ERR_ARG, "cfl");
  expect("control cfl NaN", cel_sim_set_control(sim, "cfl", NAN), CEL_ERR_ARG, "value");

  /* a valid small problem */
  for (int d = 0; d < 3; ++d) expect("grid ok", cel_grid_set_uniform(sim, d, 0.0, 1.0, 2), CEL_OK, NULL);
  expect("fractions wrong length", cel_region_fill_fractions(sim, 0, buf, 5, 1.0, 1.0, v3), CEL_ERR_SIZE, "length");
  double fr[8] = {0, 0.5, 1, 1, 2.0, 0, 0, 0};
  expect("fractions out of [0,1]", cel_region_fill_fractions(sim, 0, fr, 8, 1.0, 1.0, v3), CEL_ERR_ARG, "fractions");
  expect("fill ok", cel_region_fill_all(sim, 0, 1.0, 2.5, NULL), CEL_OK, NULL);
  expect("initialize ok", cel_sim_initialize(sim), CEL_OK, NULL);
  expect("initialize twice", cel_sim_initialize(sim), CEL_ERR_WRONG_STATE, "before cel_sim_initialize");
  expect("grid after initialize", cel_grid_set_uniform(sim, 0, 0, 1, 4), CEL_ERR_WRONG_STATE, "before cel_sim_initialize");

  /* fields */
  expect("field_read NULL buffer", cel_field_read(sim, "density", NULL, 8), CEL_ERR_NULL, "buffer");
  expect("field_read short buffer", cel_field_read(sim, "density", buf, 7), CEL_ERR_SIZE, "len");
  expect("field_read negative len", cel_field_read(sim, "density", buf, -1), CEL_ERR_SIZE, "len");
  expect("field_read unknown name", cel_field_read(sim, "densty", buf, 8), CEL_ERR_UNKNOWN, "densty");
  expect("field_read NULL name", cel_field_read(sim, NULL, buf, 8), CEL_ERR_NULL, "name");
  expect("field_shape NULL shape", cel_field_shape(sim, "density", NULL), CEL_ERR_NULL, "shape");
  expect("field_read ok", cel_field_read(sim, "density", buf, 8), CEL_OK, NULL);
  cel_summary s = {0};
  expect("summary struct_size 0", cel_sim_summary(sim, &s), CEL_ERR_ARG, "struct_size");
  expect("summary NULL", cel_sim_summary(sim, NULL), CEL_ERR_NULL, "out");
  expect("advance_to NaN", cel_sim_advance_to(sim, NAN, NULL, NULL), CEL_ERR_ARG, "t_end");
  expect("output NULL dir", cel_output_write(sim, NULL), CEL_ERR_NULL, "dir");
  expect("step ok", cel_sim_step(sim, NULL), CEL_OK, NULL);
  expect("advance_to the past", cel_sim_advance_to(sim, 0.0, NULL, NULL), CEL_WARN_END_TIME, NULL);
  expect("verify NULL left", cel_verify_riemann_density(1.4, NULL, lo, 0.5, 0.2, 0, 1, 8, buf), CEL_ERR_NULL, "left");
  if (strcmp(cel_status_message(CEL_ERR_SIZE), "a buffer length does not match the field size") != 0) {
    printf("FAIL status message table\n");
    ++failures;
  }
  if (strcmp(cel_status_message(12345), "unknown status code") != 0) { printf("FAIL unknown code message\n"); ++failures; }
  if (!CEL_VERSION_GREATER_EQUAL(0, 1, 0) || CEL_VERSION_GREATER_EQUAL(99, 0, 0) || cel_version() != CEL_VERSION ||
      CEL_VERSION != CEL_VERSION_MAJOR * 10000 + CEL_VERSION_MINOR * 100 + CEL_VERSION_PATCH || cel_abi_version() != CEL_ABI_VERSION) {
    printf("FAIL version macros\n");
    ++failures;
  }
  /* the handle is still usable after all that */
  double t = -1;
  expect("time ok", cel_sim_time(sim, &t), CEL_OK, NULL);
  cel_sim_destroy(&sim);
  if (sim != NULL) { printf("FAIL destroy did not clear the pointer\n"); ++failures; }
  printf("%d failures\n", failures);
  return failures == 0 ? 0 : 1;
}
