/* STREAM-style triad, a[i] = b[i] + s * c[i], for the machine's memory bandwidth (the
 * reference cel3d's effective bandwidth is reported against; docs/PERFORMANCE.md).
 * Counts 24 bytes per element (two reads, one write), best of the repeats, as STREAM does.
 * Written for cel3d (not the STREAM source). Build and run: bash run.sh [ELEMENTS] [THREADS]. */
#include <stdio.h>
#include <stdlib.h>
#include <omp.h>

int main(int argc, char **argv) {
    long n = argc > 1 ? atol(argv[1]) : 1L << 25;
    int repeats = 10;
    double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *c = malloc(n * sizeof *c);
    if (!a || !b || !c) {
        fprintf(stderr, "triad: cannot allocate 3 x %ld doubles\n", n);
        return 1;
    }
#pragma omp parallel for schedule(static)
    for (long i = 0; i < n; i++) {
        a[i] = 0.0;
        b[i] = 1.0;
        c[i] = 2.0;
    }
    double best = 1e30;
    for (int r = 0; r < repeats; r++) {
        double t0 = omp_get_wtime();
#pragma omp parallel for schedule(static)
        for (long i = 0; i < n; i++) a[i] = b[i] + 3.0 * c[i];
        double t = omp_get_wtime() - t0;
        if (t < best) best = t;
    }
    double check = 0.0;
    for (long i = 0; i < n; i += n / 16) check += a[i];
    printf("triad: %ld elements, %d threads, best %.6f s, %.2f GB/s (check %.1f)\n", n,
           omp_get_max_threads(), best, 24.0 * n / best / 1e9, check);
    free(a);
    free(b);
    free(c);
    return 0;
}
