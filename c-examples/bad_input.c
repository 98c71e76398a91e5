/* Hostile input through the cel3d C API: NULL handles and buffers, wrong lengths, NaN, negative
 * and zero parameters, unknown ids and names, calls in the wrong order. Every call must return
 * a negative status with a message naming the argument or the expected call; nothing may crash
 * (the ctest also runs this program under valgrind when it is installed). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cel3d.h"

static int failures = 0;
static int log_records = 0;
/* inside-function for cel_region_fill_function: a sphere of radius 0.3 about (0.5, 0.5, 0.5) */
static double ball(const double *x, void *user) {
  (void)user;
  double r2 = (x[0] - 0.5) * (x[0] - 0.5) + (x[1] - 0.5) * (x[1] - 0.5) + (x[2] - 0.5) * (x[2] - 0.5);
  return sqrt(r2) - 0.3;
}
static void on_log(int32_t level, const char *message, void *user) {
  (void)user;
  if (level >= CEL_LOG_ERROR && level <= CEL_LOG_TRACE && message != NULL) ++log_records;
}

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
  double nodes[3] = {0.0, 0.5, 0.4};
  double seg[4] = {0.0, 1.0, -0.1, 0.1};
  double hjc[CEL_HJC_PARAMETERS] = {0};
  double tip[3] = {0, 0, 0}, ax[3] = {0, 0, 1}, vel[3] = {0, 0, 300};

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


  /* every export that takes a handle, with a NULL handle */
  {
    int32_t i32 = 0;
    int64_t i64 = 0, shape[3];
    cel_summary sm;
    sm.struct_size = sizeof sm;
    cel_projectile_state ps;
    ps.struct_size = sizeof ps;
    double one = 1.0;
    expect("set_nodes NULL handle", cel_grid_set_nodes(NULL, 0, nodes, 3), CEL_ERR_NULL, "sim");
    expect("set_graded NULL handle", cel_grid_set_graded(NULL, 0, seg, 1), CEL_ERR_NULL, "sim");
    expect("boundary NULL handle", cel_boundary_set(NULL, 0, 0, "outflow"), CEL_ERR_NULL, "sim");
    expect("add_ideal_gas NULL handle", cel_material_add_ideal_gas(NULL, "g", 1.4, &i32), CEL_ERR_NULL, "sim");
    expect("add_void NULL handle", cel_material_add_void(NULL, "v", &i32), CEL_ERR_NULL, "sim");
    expect("add_mie_gruneisen NULL handle", cel_material_add_mie_gruneisen(NULL, "s", 7860, 4600, 2, 0.4, 1.3, 0, 0, &i32), CEL_ERR_NULL, "sim");
    expect("add_preset NULL handle", cel_material_add_preset(NULL, "rebar-steel", "b", &i32), CEL_ERR_NULL, "sim");
    expect("add_hjc NULL handle", cel_material_add_hjc(NULL, "c", hjc, CEL_HJC_PARAMETERS, &i32), CEL_ERR_NULL, "sim");
    expect("set_elastic_plastic NULL handle", cel_material_set_elastic_plastic(NULL, 0, 80e9, 4e8), CEL_ERR_NULL, "sim");
    expect("set_johnson_cook NULL handle", cel_material_set_johnson_cook(NULL, 0, 80e9, 1e8, 1e8, 0.3, 0.01, 1.0, 1.0, 300, 1800, 460), CEL_ERR_NULL, "sim");
    expect("set_priority NULL handle", cel_material_set_priority(NULL, 0, 1), CEL_ERR_NULL, "sim");
    expect("fill_all NULL handle", cel_region_fill_all(NULL, 0, 1.0, 1.0, NULL), CEL_ERR_NULL, "sim");
    expect("fill_box NULL handle", cel_region_fill_box(NULL, 0, lo, hi, 1.0, 1.0, v3), CEL_ERR_NULL, "sim");
    expect("fill_sphere NULL handle", cel_region_fill_sphere(NULL, 0, lo, 1.0, 1.0, 1.0, v3), CEL_ERR_NULL, "sim");
    expect("fill_cylinder NULL handle", cel_region_fill_cylinder(NULL, 0, lo, hi, 1.0, 1.0, 1.0, v3), CEL_ERR_NULL, "sim");
    expect("fill_stl NULL handle", cel_region_fill_stl(NULL, 0, "x.stl", 1.0, 1.0, 1.0, v3), CEL_ERR_NULL, "sim");
    expect("fill_function NULL handle", cel_region_fill_function(NULL, 0, ball, NULL, 1.0, 1.0, v3), CEL_ERR_NULL, "sim");
    expect("fill_fractions NULL handle", cel_region_fill_fractions(NULL, 0, buf, 8, 1.0, 1.0, v3), CEL_ERR_NULL, "sim");
    expect("deposit NULL handle", cel_region_deposit_energy(NULL, lo, 0.0, 1.0), CEL_ERR_NULL, "sim");
    expect("velocity_set_radial NULL handle", cel_velocity_set_radial(NULL, lo, -1.0), CEL_ERR_NULL, "sim");
    expect("field_shape NULL handle", cel_field_shape(NULL, "density", shape), CEL_ERR_NULL, "sim");
    expect("summary NULL handle", cel_sim_summary(NULL, &sm), CEL_ERR_NULL, "sim");
    expect("output_write NULL handle", cel_output_write(NULL, "/tmp"), CEL_ERR_NULL, "sim");
    expect("projectile_set NULL handle", cel_projectile_set(NULL, "ogive", 3.0, 0.0762, 0.53, 13.0, tip, ax, vel), CEL_ERR_NULL, "sim");
    expect("set_angular_velocity NULL handle", cel_projectile_set_angular_velocity(NULL, v3), CEL_ERR_NULL, "sim");
    expect("set_inertia NULL handle", cel_projectile_set_inertia(NULL, 1.0, 1.0), CEL_ERR_NULL, "sim");
    expect("set_friction NULL handle", cel_projectile_set_friction(NULL, 0.1), CEL_ERR_NULL, "sim");
    expect("get_state NULL handle", cel_projectile_get_state(NULL, &ps), CEL_ERR_NULL, "sim");
    expect("rebar_add_bar NULL handle", cel_rebar_add_bar(NULL, 0, tip, vel, 0.02, 0), CEL_ERR_NULL, "sim");
    expect("rebar_set_eta NULL handle", cel_rebar_set_eta(NULL, 4), CEL_ERR_NULL, "sim");
    expect("checkpoint NULL handle", cel_sim_checkpoint(NULL, "/tmp/x.cel3d"), CEL_ERR_NULL, "sim");
    expect("set_control NULL handle", cel_sim_set_control(NULL, "cfl", 0.5), CEL_ERR_NULL, "sim");
    expect("advance_to NULL handle", cel_sim_advance_to(NULL, 1.0, NULL, NULL), CEL_ERR_NULL, "sim");
    expect("time NULL handle", cel_sim_time(NULL, &one), CEL_ERR_NULL, "sim");
    expect("cycle NULL handle", cel_sim_cycle(NULL, &i64), CEL_ERR_NULL, "sim");
    expect("state NULL handle", cel_sim_state(NULL), CEL_ERR_NULL, "sim");
    cel_view vw;
    vw.struct_size = sizeof vw;
    expect("step_max NULL handle", cel_sim_step_max(NULL, 1.0, &one), CEL_ERR_NULL, "sim");
    expect("stable_dt NULL handle", cel_sim_stable_dt(NULL, &one), CEL_ERR_NULL, "sim");
    cel_dt_limit dl;
    dl.struct_size = sizeof dl;
    expect("dt_limit NULL handle", cel_sim_dt_limit(NULL, &dl), CEL_ERR_NULL, "sim");
    expect("field_view NULL handle", cel_field_view(NULL, "density", &vw), CEL_ERR_NULL, "sim");
    if (strstr(cel_sim_last_error(NULL), "NULL") == NULL) { printf("FAIL last_error(NULL)\n"); ++failures; }
    if (cel_has_feature(NULL) != 0 || cel_has_feature("warp-drive") != 0 ||
        (cel_has_feature("hdf5") != 0 && cel_has_feature("hdf5") != 1) || cel_version_string() == NULL) {
      printf("FAIL cel_has_feature / cel_version_string\n");
      ++failures;
    }
    expect("restart NULL out", cel_sim_restart("x.cel3d", NULL, NULL), CEL_ERR_NULL, "out_sim");
    expect("create_mpi NULL out", cel_sim_create_mpi(NULL, 0, NULL), CEL_ERR_NULL, "out_sim");
    {
      /* without MPI initialised (this program never calls MPI_Init) the call is refused */
      cel_sim *m = (cel_sim *)&one;
      int st = cel_sim_create_mpi(NULL, 0, &m);
      int want = cel_has_feature("mpi") ? CEL_ERR_MPI : CEL_ERR_NOT_BUILT;
      expect("create_mpi without MPI", st, want, cel_has_feature("mpi") ? "not initialised" : "without the 'mpi' feature");
      if (m != NULL) { printf("FAIL create_mpi left *out_sim set\n"); ++failures; }
    }
    {
      cel_sim *m = NULL;
      expect("restart_mpi NULL out", cel_sim_restart_mpi("x.cel3d", NULL, 0, NULL), CEL_ERR_NULL, "out_sim");
      expect("restart_mpi NULL path", cel_sim_restart_mpi(NULL, NULL, 0, &m), CEL_ERR_NULL, "path");
      int want = cel_has_feature("mpi") ? CEL_ERR_MPI : CEL_ERR_NOT_BUILT;
      expect("restart_mpi without MPI", cel_sim_restart_mpi("x.cel3d", NULL, 0, &m), want,
             cel_has_feature("mpi") ? "not initialised" : "without the 'mpi' feature");
    }
    expect("set_decomposition NULL handle", cel_sim_set_decomposition(NULL, 1, 1, 1), CEL_ERR_NULL, "sim");
    {
      int64_t o3[3], c3[3];
      int r, n;
      expect("local_box NULL handle", cel_sim_local_box(NULL, o3, c3, &r, &n), CEL_ERR_NULL, "sim");
    }
  }

  /* logging: bad level, then info records through the callback */
  expect("log level 9", cel_set_log_callback(on_log, NULL, 9), CEL_ERR_ARG, "level");
  expect("log level -1", cel_set_log_callback(on_log, NULL, -1), CEL_ERR_ARG, "level");
  expect("log callback", cel_set_log_callback(on_log, NULL, CEL_LOG_INFO), CEL_OK, NULL);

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
  expect("grid nodes decreasing", cel_grid_set_nodes(sim, 0, nodes, 3), CEL_ERR_ARG, "increasing");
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
  /* rebar (no valid bar is declared on this handle) */
  {
    double b0[3] = {0.1, 0.1, 0.1}, b1[3] = {0.9, 0.1, 0.1}, bnan[3] = {0.1, NAN, 0.1};
    double ends2[6] = {0.9, 0.1, 0.1, 0.9, 0.2, 0.1}, starts2[6] = {0.1, 0.1, 0.1, 0.1, 0.2, 0.1}, d2[2] = {0.02, -1.0};
    double mlo[3] = {0, 0, 0}, mhi[3] = {1, 1, 0};
    int32_t nbars = -1;
    int64_t np = -1;
    expect("rebar unknown material", cel_rebar_add_bar(sim, 99, b0, b1, 0.02, 0), CEL_ERR_UNKNOWN, "material");
    expect("rebar NULL start", cel_rebar_add_bar(sim, steel, NULL, b1, 0.02, 0), CEL_ERR_NULL, "start");
    expect("rebar NaN end point", cel_rebar_add_bar(sim, steel, bnan, b1, 0.02, 0), CEL_ERR_ARG, "bar end point");
    expect("rebar NaN diameter", cel_rebar_add_bar(sim, steel, b0, b1, NAN, 0), CEL_ERR_ARG, "diameter");
    expect("rebar zero length", cel_rebar_add_bar(sim, steel, b0, b0, 0.02, 0), CEL_ERR_ARG, "distinct");
    expect("rebar negative id", cel_rebar_add_bar(sim, steel, b0, b1, 0.02, -3), CEL_ERR_ARG, "bar_id");
    expect("rebar of a gas", cel_rebar_add_bar(sim, id, b0, b1, 0.02, 0), CEL_ERR_ARG, "Mie-Grueneisen");
    expect("rebar of hjc", cel_rebar_add_bar(sim, conc, b0, b1, 0.02, 0), CEL_ERR_ARG, "Mie-Grueneisen");
    expect("rebar bars negative count", cel_rebar_add_bars(sim, steel, -1, starts2, ends2, d2, NULL), CEL_ERR_SIZE, "count");
    expect("rebar bars NULL diameters", cel_rebar_add_bars(sim, steel, 2, starts2, ends2, NULL, NULL), CEL_ERR_NULL, "diameters");
    expect("rebar bars bad second", cel_rebar_add_bars(sim, steel, 2, starts2, ends2, d2, NULL), CEL_ERR_ARG, "bar 1");
    expect("rebar mat axis 3", cel_rebar_add_mat(sim, steel, 3, 0.0, 1.0, 0.03, 0.2, 0.0, 0.02, mlo, mhi, 0, &nbars), CEL_ERR_ARG, "axis");
    expect("rebar mat zero spacing", cel_rebar_add_mat(sim, steel, 2, 0.0, 1.0, 0.03, 0.0, 0.0, 0.02, mlo, mhi, 0, &nbars), CEL_ERR_ARG, "spacing");
    expect("rebar mat inward 0", cel_rebar_add_mat(sim, steel, 2, 0.0, 0.0, 0.03, 0.2, 0.0, 0.02, mlo, mhi, 0, &nbars), CEL_ERR_ARG, "inward");
    expect("rebar mat NULL lo", cel_rebar_add_mat(sim, steel, 2, 0.0, 1.0, 0.03, 0.2, 0.0, 0.02, NULL, mhi, 0, &nbars), CEL_ERR_NULL, "lo");
    expect("rebar eta 1", cel_rebar_set_eta(sim, 1), CEL_ERR_ARG, "eta");
    expect("rebar count before initialize", cel_rebar_count(sim, &np), CEL_ERR_WRONG_STATE, "cel_sim_initialize");
    expect("rebar read NULL quantity", cel_rebar_read(sim, NULL, buf, 8), CEL_ERR_NULL, "quantity");
  }
  /* rigid projectile */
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
  expect("angular velocity before set", cel_projectile_set_angular_velocity(sim, v3), CEL_ERR_WRONG_STATE, "cel_projectile_set");
  expect("inertia before set", cel_projectile_set_inertia(sim, 1.0, 1.0), CEL_ERR_WRONG_STATE, "cel_projectile_set");
  {
    cel_sim *p = NULL;
    double wnan[3] = {0, NAN, 0};
    expect("second handle", cel_sim_create(&cfg, &p), CEL_OK, NULL);
    expect("projectile ok", cel_projectile_set(p, "ogive", 3.0, 0.0762, 0.53, 13.0, tip, ax, vel), CEL_OK, NULL);
    expect("angular velocity NaN", cel_projectile_set_angular_velocity(p, wnan), CEL_ERR_ARG, "omega");
    expect("angular velocity NULL", cel_projectile_set_angular_velocity(p, NULL), CEL_ERR_NULL, "omega");
    expect("inertia negative", cel_projectile_set_inertia(p, -1.0, 1.0), CEL_ERR_ARG, "axial");
    expect("inertia NaN", cel_projectile_set_inertia(p, 1.0, NAN), CEL_ERR_ARG, "transverse");
    expect("friction negative", cel_projectile_set_friction(p, -0.1), CEL_ERR_ARG, "mu");
    expect("initialize without void", cel_sim_initialize(p), CEL_ERR_WRONG_STATE, "axis");
    cel_sim_destroy(&p);
  }
  expect("void NULL name", cel_material_add_void(sim, NULL, &id), CEL_ERR_NULL, "name");
  expect("void NULL id", cel_material_add_void(sim, "empty", NULL), CEL_ERR_NULL, "id");
  expect("radial NULL centre", cel_velocity_set_radial(sim, NULL, -1.0), CEL_ERR_NULL, "centre");
  expect("radial NaN speed", cel_velocity_set_radial(sim, lo, NAN), CEL_ERR_ARG, "speed");
  expect("cycle before initialize", cel_sim_cycle(sim, (int64_t *)buf), CEL_ERR_WRONG_STATE, "cel_sim_initialize");
  expect("checkpoint before initialize", cel_sim_checkpoint(sim, "/tmp/cel3d_never.cel3d"), CEL_ERR_WRONG_STATE, "cel_sim_initialize");
  {
    int64_t o3[3], c3[3];
    int r, n;
    expect("local_box before initialize", cel_sim_local_box(sim, o3, c3, &r, &n), CEL_ERR_WRONG_STATE, "cel_sim_initialize");
    expect("local_box NULL offset", cel_sim_local_box(sim, NULL, c3, &r, &n), CEL_ERR_NULL, "offset");
    expect("decomposition negative", cel_sim_set_decomposition(sim, -1, 1, 1), CEL_ERR_ARG, "positive");
    expect("decomposition mixed zero", cel_sim_set_decomposition(sim, 0, 2, 1), CEL_ERR_ARG, "positive");
    expect("decomposition automatic", cel_sim_set_decomposition(sim, 0, 0, 0), CEL_OK, NULL);
  }
  if (cel_sim_state(sim) != 0) { printf("FAIL state not describing\n"); ++failures; }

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
  expect("stl before grid", cel_region_fill_stl(sim, 0, "/nonexistent.stl", 1.0, 1.0, 1.0, v3), CEL_ERR_IO, "nonexistent");
  expect("function before grid", cel_region_fill_function(sim, 0, ball, NULL, 1.0, 1.0, v3), CEL_ERR_WRONG_STATE, "axes");
  expect("fractions before grid", cel_region_fill_fractions(sim, 0, buf, 8, 1.0, 1.0, v3), CEL_ERR_WRONG_STATE, "axes");
  expect("deposit zero energy", cel_region_deposit_energy(sim, lo, 0.0, 0.0), CEL_ERR_ARG, "energy");
  expect("control unknown", cel_sim_set_control(sim, "warp", 1.0), CEL_ERR_UNKNOWN, "warp");
  expect("control cfl 2", cel_sim_set_control(sim, "cfl", 2.0), CEL_ERR_ARG, "cfl");
  expect("control cfl NaN", cel_sim_set_control(sim, "cfl", NAN), CEL_ERR_ARG, "value");
  expect("control contact_band 3", cel_sim_set_control(sim, "contact_band", 3.0), CEL_ERR_ARG, "contact_band");
  expect("control exclusion_paid 0.5", cel_sim_set_control(sim, "exclusion_paid", 0.5), CEL_ERR_ARG, "exclusion_paid");

  /* a valid small problem */
  for (int d = 0; d < 3; ++d) expect("grid ok", cel_grid_set_uniform(sim, d, 0.0, 1.0, 2), CEL_OK, NULL);
  expect("stl NULL path", cel_region_fill_stl(sim, 0, NULL, 1.0, 1.0, 1.0, v3), CEL_ERR_NULL, "path");
  expect("stl bad scale", cel_region_fill_stl(sim, 0, "x.stl", -1.0, 1.0, 1.0, v3), CEL_ERR_ARG, "scale");
  expect("stl missing file", cel_region_fill_stl(sim, 0, "no-such.stl", 1.0, 1.0, 1.0, v3), CEL_ERR_IO, "no-such.stl");
  expect("stl unknown material", cel_region_fill_stl(sim, 9, "x.stl", 1.0, 1.0, 1.0, v3), CEL_ERR_UNKNOWN, "material");
  expect("function NULL", cel_region_fill_function(sim, 0, NULL, NULL, 1.0, 1.0, v3), CEL_ERR_NULL, "inside");
  expect("function zero density", cel_region_fill_function(sim, 0, ball, NULL, 0.0, 1.0, v3), CEL_ERR_ARG, "density");
  expect("function ok", cel_region_fill_function(sim, 0, ball, NULL, 2.0, 1.0, v3), CEL_OK, NULL);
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
  /* running-phase calls of the remaining exports */
  {
    int64_t cyc = -1;
    /* host-controlled stepping and views */
    double sdt = -1, taken = -1;
    cel_view vw;
    vw.struct_size = sizeof vw;
    expect("stable_dt NULL out", cel_sim_stable_dt(sim, NULL), CEL_ERR_NULL, "dt");
    expect("stable_dt ok", cel_sim_stable_dt(sim, &sdt), CEL_OK, NULL);
    cel_dt_limit dl;
    expect("dt_limit NULL out", cel_sim_dt_limit(sim, NULL), CEL_ERR_NULL, "out");
    dl.struct_size = 0;
    expect("dt_limit struct_size 0", cel_sim_dt_limit(sim, &dl), CEL_ERR_ARG, "struct_size");
    dl.struct_size = sizeof dl;
    expect("dt_limit ok", cel_sim_dt_limit(sim, &dl), CEL_OK, NULL);
    if (!(dl.step >= sdt * (1.0 - 1e-12)) || dl.cell[0] < 0 || dl.axis < 0 || dl.axis > 2) {
      printf("FAIL dt_limit contents: step %g (stable %g), cell %lld, axis %lld\n", dl.step, sdt, (long long)dl.cell[0], (long long)dl.axis);
      ++failures;
    }
    expect("step_max zero", cel_sim_step_max(sim, 0.0, &taken), CEL_ERR_ARG, "dt_max");
    expect("step_max NaN", cel_sim_step_max(sim, NAN, &taken), CEL_ERR_ARG, "dt_max");
    expect("step_max negative", cel_sim_step_max(sim, -1.0, &taken), CEL_ERR_ARG, "dt_max");
    expect("view NULL out", cel_field_view(sim, "density", NULL), CEL_ERR_NULL, "view");
    expect("view NULL name", cel_field_view(sim, NULL, &vw), CEL_ERR_NULL, "name");
    expect("view computed field", cel_field_view(sim, "sie", &vw), CEL_ERR_UNKNOWN, "cel_field_read");
    expect("view unknown field", cel_field_view(sim, "densty", &vw), CEL_ERR_UNKNOWN, "densty");
    vw.struct_size = 0;
    expect("view struct_size 0", cel_field_view(sim, "density", &vw), CEL_ERR_ARG, "struct_size");
    vw.struct_size = sizeof vw;
    expect("view ok", cel_field_view(sim, "density", &vw), CEL_OK, NULL);
    expect("read for the view", cel_field_read(sim, "density", buf, 8), CEL_OK, NULL);
    if (vw.shape[0] != 2 || vw.location != 0 || vw.data[0] != buf[0]) { printf("FAIL view contents\n"); ++failures; }
    expect("cycle NULL out", cel_sim_cycle(sim, NULL), CEL_ERR_NULL, "cycle");
    expect("cycle ok", cel_sim_cycle(sim, &cyc), CEL_OK, NULL);
    if (cyc != 1 || cel_sim_state(sim) != 1) { printf("FAIL cycle %lld / state %d\n", (long long)cyc, cel_sim_state(sim)); ++failures; }
    expect("radial after initialize", cel_velocity_set_radial(sim, lo, -1.0), CEL_ERR_WRONG_STATE, "before cel_sim_initialize");
    expect("void after initialize", cel_material_add_void(sim, "empty", &id), CEL_ERR_WRONG_STATE, "before cel_sim_initialize");
    expect("projectile state without projectile", cel_projectile_get_state(sim, &pst), CEL_ERR_WRONG_STATE, "projectile");
    /* checkpoint and restart */
    const char *ck = "cel3d_bad_input.cel3d";
    expect("checkpoint NULL path", cel_sim_checkpoint(sim, NULL), CEL_ERR_NULL, "path");
    expect("checkpoint empty path", cel_sim_checkpoint(sim, ""), CEL_ERR_ARG, "path");
    expect("checkpoint unwritable", cel_sim_checkpoint(sim, "/nonexistent-dir/x.cel3d"), CEL_ERR_IO, "nonexistent-dir");
    expect("checkpoint ok", cel_sim_checkpoint(sim, ck), CEL_OK, NULL);
    cel_sim *r = NULL;
    expect("restart NULL path", cel_sim_restart(NULL, NULL, &r), CEL_ERR_NULL, "path");
    expect("restart missing file", cel_sim_restart("no-such-checkpoint.cel3d", NULL, &r), CEL_ERR_IO, "no-such-checkpoint");
    cel_config badcfg = {sizeof(cel_config), -1, 0};
    expect("restart bad config", cel_sim_restart(ck, &badcfg, &r), CEL_ERR_ARG, "threads");
    FILE *f = fopen("cel3d_bad_input_truncated.cel3d", "wb");
    if (f) { fwrite("CEL3DCKP\1\0\0\0", 1, 12, f); fclose(f); }
    expect("restart truncated", cel_sim_restart("cel3d_bad_input_truncated.cel3d", NULL, &r), CEL_ERR_IO, "not a usable checkpoint");
    if (r != NULL) { printf("FAIL out_sim not NULL after a failed restart\n"); ++failures; }
    remove("cel3d_bad_input_truncated.cel3d");
    expect("restart ok", cel_sim_restart(ck, &cfg, &r), CEL_OK, NULL);
    int64_t rc = -1;
    double rt = -1, t0 = -2;
    cel_sim_cycle(r, &rc);
    cel_sim_time(r, &rt);
    cel_sim_time(sim, &t0);
    if (rc != cyc || rt != t0) { printf("FAIL restart gives cycle %lld t %g\n", (long long)rc, rt); ++failures; }
    expect("restarted step", cel_sim_step(r, NULL), CEL_OK, NULL);
    cel_sim_destroy(&r);
    remove(ck);
  }

  /* calls after an error: a handle driven unstable (CFL 5 from the first step) is poisoned */
  {
    cel_sim *u = NULL;
    int32_t gas = -1, st = CEL_OK;
    double o[3] = {0, 0, 0};
    expect("unstable handle", cel_sim_create(&cfg, &u), CEL_OK, NULL);
    for (int d = 0; d < 3; ++d) cel_grid_set_uniform(u, d, 0.0, 1.2, 8);
    cel_material_add_ideal_gas(u, "gas", 1.4, &gas);
    cel_region_fill_all(u, gas, 1.0, 1e-6, NULL);
    cel_region_deposit_energy(u, o, 0.0, 0.1);
    expect("cfl 5 refused", cel_sim_set_control(u, "cfl", 5.0), CEL_ERR_ARG, "cfl_unchecked");
    expect("cfl_unchecked", cel_sim_set_control(u, "cfl_unchecked", 1.0), CEL_OK, NULL);
    expect("cfl 5", cel_sim_set_control(u, "cfl", 5.0), CEL_OK, NULL);
    expect("first step at cfl", cel_sim_set_control(u, "dt_initial_fraction", 1.0), CEL_OK, NULL);
    expect("unstable initialize", cel_sim_initialize(u), CEL_OK, NULL);
    int n = 0;
    while (n < 10 && (st = cel_sim_step(u, NULL)) == CEL_OK) ++n;
    expect("goes unstable", st, CEL_ERR_UNSTABLE, "cell (");
    if (strstr(cel_sim_last_error(u), "field '") == NULL || strstr(cel_sim_last_error(u), "cycle ") == NULL) {
      printf("FAIL unstable message lacks field/cycle: %s\n", cel_sim_last_error(u));
      ++failures;
    }
    expect("step after error", cel_sim_step(u, NULL), CEL_ERR_POISONED, "poisoned");
    expect("field_read after error", cel_field_read(u, "density", buf, 8), CEL_ERR_POISONED, "poisoned");
    expect("output after error", cel_output_write(u, "cel3d_never_written"), CEL_ERR_POISONED, "poisoned");
    expect("checkpoint after error", cel_sim_checkpoint(u, "cel3d_never.cel3d"), CEL_ERR_POISONED, "poisoned");
    cel_summary us;
    us.struct_size = sizeof us;
    expect("summary after error", cel_sim_summary(u, &us), CEL_ERR_POISONED, "poisoned");
    expect("advance after error", cel_sim_advance_to(u, 1.0, NULL, NULL), CEL_ERR_POISONED, "poisoned");
    if (cel_sim_state(u) != 2) { printf("FAIL state after error %d\n", cel_sim_state(u)); ++failures; }
    cel_sim_destroy(&u);
    cel_sim_destroy(&u); /* second destroy through the cleared pointer: no-op */
  }

  if (log_records < 3) { printf("FAIL only %d log records (initialise, checkpoint, restart, instability)\n", log_records); ++failures; }
  expect("log off", cel_set_log_callback(NULL, NULL, CEL_LOG_OFF), CEL_OK, NULL);

  /* the handle is still usable after all that */
  double t = -1;
  expect("time ok", cel_sim_time(sim, &t), CEL_OK, NULL);
  cel_sim_destroy(&sim);
  if (sim != NULL) { printf("FAIL destroy did not clear the pointer\n"); ++failures; }
  cel_sim_destroy(&sim); /* second destroy through the cleared pointer: no-op */
  printf("%d failures\n", failures);
  return failures == 0 ? 0 : 1;
}
