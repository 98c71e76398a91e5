/* A C host code that owns MPI: it initialises MPI, splits MPI_COMM_WORLD into two groups and
 * runs one cel3d simulation per group at the same time (a point blast in a gas cube; the two
 * groups deposit different energies), each decomposed over its group's ranks through
 * cel_sim_create_mpi. Every rank also runs the same scene alone (cel_sim_create, no MPI) and
 * checks that its box of the decomposed run holds the same bits, and that the totals are the
 * same bits. After cel_sim_destroy the host still uses MPI (an Allreduce of the verdicts) and
 * frees its own communicator. Run with an even rank count, e.g. mpiexec -n 4 (two groups of 2).
 * Prints "rank r/n ok" on every rank that passed. */
#include <math.h>
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cel3d.h"

#define N 16

static int fail(const char *what, int32_t st) {
  fprintf(stderr, "%s failed (%d): %s\n", what, st, cel_last_error());
  return 1;
}

/* The scene: ideal gas in [0, 1]^3, symmetry planes, energy `e` deposited at the corner. */
static int describe(cel_sim *sim, double e) {
  int32_t st, gas;
  for (int d = 0; d < 3; ++d)
    if ((st = cel_grid_set_uniform(sim, d, 0.0, 1.0, N)) != CEL_OK) return fail("grid", st);
  if ((st = cel_material_add_ideal_gas(sim, "gas", 1.4, &gas)) != CEL_OK) return fail("material", st);
  if ((st = cel_region_fill_all(sim, gas, 1.0, 1e-3, NULL)) != CEL_OK) return fail("fill", st);
  double c[3] = {0.0, 0.0, 0.0};
  if ((st = cel_region_deposit_energy(sim, c, 0.2, e)) != CEL_OK) return fail("deposit", st);
  if ((st = cel_sim_initialize(sim)) != CEL_OK) return fail("initialize", st);
  return 0;
}

static int run(cel_sim *sim, double t_end, cel_summary *s) {
  int32_t st = cel_sim_advance_to(sim, t_end, NULL, NULL);
  if (st != CEL_OK) return fail("advance_to", st);
  s->struct_size = sizeof *s;
  if ((st = cel_sim_summary(sim, s)) != CEL_OK) return fail("summary", st);
  return 0;
}

int main(int argc, char **argv) {
  int provided, world_rank, world_size;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &world_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &world_size);
  int group = world_rank % 2;
  MPI_Comm comm;
  MPI_Comm_split(MPI_COMM_WORLD, group, world_rank, &comm);
  const double energy = group == 0 ? 0.05 : 0.08, t_end = 0.12;

  int bad = 0;
  cel_config cfg = {sizeof(cel_config), 1, 0};
  cel_sim *par = NULL, *ser = NULL;
  int32_t st = cel_sim_create_mpi(&cfg, (int32_t)MPI_Comm_c2f(comm), &par);
  if (st != CEL_OK) bad |= fail("cel_sim_create_mpi", st);
  if (!bad) bad |= describe(par, energy);
  cel_summary sp, ss;
  if (!bad) bad |= run(par, t_end, &sp);
  int64_t off[3] = {0, 0, 0}, cells[3] = {0, 0, 0};
  int rank = -1, ranks = -1;
  if (!bad && (st = cel_sim_local_box(par, off, cells, &rank, &ranks)) != CEL_OK) bad |= fail("local_box", st);
  int group_size;
  MPI_Comm_size(comm, &group_size);
  if (!bad && ranks != group_size) {
    fprintf(stderr, "local_box: %d ranks, the group has %d\n", ranks, group_size);
    bad = 1;
  }
  /* the same scene on this rank alone */
  if (!bad && (st = cel_sim_create(&cfg, &ser)) != CEL_OK) bad |= fail("cel_sim_create", st);
  if (!bad) bad |= describe(ser, energy);
  if (!bad) bad |= run(ser, t_end, &ss);
  if (!bad) {
    const char *fields[] = {"density", "pressure", "velocity_x", "sie"};
    int64_t nloc = cells[0] * cells[1] * cells[2];
    double *mine = malloc(sizeof(double) * (size_t)nloc), *all = malloc(sizeof(double) * N * N * N);
    for (int f = 0; f < 4 && !bad; ++f) {
      if ((st = cel_field_read(par, fields[f], mine, nloc)) != CEL_OK) bad |= fail("field_read (box)", st);
      if (!bad && (st = cel_field_read(ser, fields[f], all, N * N * N)) != CEL_OK) bad |= fail("field_read", st);
      for (int64_t k = 0; k < cells[2] && !bad; ++k)
        for (int64_t j = 0; j < cells[1] && !bad; ++j)
          for (int64_t i = 0; i < cells[0]; ++i) {
            double a = mine[i + cells[0] * (j + cells[1] * k)];
            double b = all[(off[0] + i) + N * ((off[1] + j) + N * (off[2] + k))];
            if (memcmp(&a, &b, sizeof a) != 0) {
              fprintf(stderr, "rank %d: %s differs at cell (%lld, %lld, %lld): %.17g vs %.17g\n", world_rank,
                      fields[f], (long long)(off[0] + i), (long long)(off[1] + j), (long long)(off[2] + k), a, b);
              bad = 1;
              break;
            }
          }
    }
    free(mine);
    free(all);
    if (!bad && (sp.cycle != ss.cycle || memcmp(&sp.mass, &ss.mass, sizeof sp.mass) != 0 ||
                 memcmp(&sp.total_energy, &ss.total_energy, sizeof sp.total_energy) != 0)) {
      fprintf(stderr, "rank %d: totals differ: cycle %lld/%lld, mass %.17g/%.17g, energy %.17g/%.17g\n", world_rank,
              (long long)sp.cycle, (long long)ss.cycle, sp.mass, ss.mass, sp.total_energy, ss.total_energy);
      bad = 1;
    }
  }
  cel_sim_destroy(&par);
  cel_sim_destroy(&ser);
  /* MPI is still the host's: reduce the verdicts, free the host's own communicator */
  int any_bad = 0;
  MPI_Allreduce(&bad, &any_bad, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Comm_free(&comm);
  if (!any_bad)
    printf("rank %d/%d ok (group %d: box %lldx%lldx%lld at %lld,%lld,%lld of %d ranks, %lld cycles)\n", world_rank,
           world_size, group, (long long)cells[0], (long long)cells[1], (long long)cells[2], (long long)off[0],
           (long long)off[1], (long long)off[2], ranks, (long long)sp.cycle);
  MPI_Finalize();
  return any_bad;
}
