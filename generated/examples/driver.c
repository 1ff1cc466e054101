/* Standalone use of the generated C: no Python, no CasADi, only libc and libm.
 *
 * Build against one generated model, e.g. the REMUS 100 (CAVR) 6DOF:
 *   cc -O2 -DMODEL=remus100_cavr_6dof -DMODEL_HEADER='"remus100_cavr_6dof.h"' -I../remus100_cavr \
 *      driver.c ../remus100_cavr/remus100_cavr_6dof.c -lm -o driver
 * Reads from standard input: x (NX numbers), u (NU), p (NP), dt [s], n_steps. Prints, one number per
 * line: xdot = f(x, u, p) (NX), A = df/dx and B = df/du column-major (NX*NX, NX*NU), the state after
 * n_steps RK4 steps with u held (NX), from MODEL_rollout.
 */
#include <stdio.h>
#include <stdlib.h>
#include MODEL_HEADER

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define FN(name) CAT(MODEL, name)

static int read_numbers(double* out, long n) {
  long i;
  for (i = 0; i < n; ++i)
    if (scanf("%lf", &out[i]) != 1) return 1;
  return 0;
}

static void print_numbers(const double* v, long n) {
  long i;
  for (i = 0; i < n; ++i) printf("%.17g\n", v[i]);
}

int main(void) {
  const long nx = FN(_ode_sparsity_in)(0)[0], nu = FN(_ode_sparsity_in)(1)[0], np = FN(_ode_sparsity_in)(2)[0];
  double *x = malloc(nx * sizeof(double)), *u = malloc(nu * sizeof(double)), *p = malloc((np + 1) * sizeof(double));
  double *xdot = malloc(nx * sizeof(double)), *A = malloc(nx * nx * sizeof(double));
  double *B = malloc(nx * nu * sizeof(double)), *U, *X;
  double dt, steps;
  const double* arg[FN(_jacobians_SZ_ARG) > FN(_ode_SZ_ARG) ? FN(_jacobians_SZ_ARG) : FN(_ode_SZ_ARG)];
  double* res[FN(_jacobians_SZ_RES) > FN(_ode_SZ_RES) ? FN(_jacobians_SZ_RES) : FN(_ode_SZ_RES)];
  casadi_int iw[FN(_jacobians_SZ_IW) + FN(_ode_SZ_IW) + 1];
  double w[FN(_jacobians_SZ_W) + FN(_ode_SZ_W) + 1];
  long k, n_steps;
  if (read_numbers(x, nx) || read_numbers(u, nu) || read_numbers(p, np) || read_numbers(&dt, 1)
      || read_numbers(&steps, 1)) {
    fprintf(stderr, "driver: expected %ld + %ld + %ld numbers, dt and n_steps on standard input\n", nx, nu, np);
    return 2;
  }
  arg[0] = x; arg[1] = u; arg[2] = p;
  res[0] = xdot;
  if (FN(_ode)(arg, res, iw, w, 0)) return 1;
  res[0] = A; res[1] = B;
  if (FN(_jacobians)(arg, res, iw, w, 0)) return 1;
  n_steps = (long)steps;
  U = malloc(n_steps * nu * sizeof(double));
  X = malloc((n_steps + 1) * nx * sizeof(double));
  for (k = 0; k < n_steps * nu; ++k) U[k] = u[k % nu];
  if (FN(_rollout)(x, U, p, dt, n_steps, X)) return 1;
  print_numbers(xdot, nx);
  print_numbers(A, nx * nx);
  print_numbers(B, nx * nu);
  print_numbers(X + n_steps * nx, nx);
  return 0;
}
