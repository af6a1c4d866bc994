#pragma once
// How the OpenMP threads wait between the engine's parallel regions. libgomp reads GOMP_SPINCOUNT
// and OMP_WAIT_POLICY once, when it loads, before main(). Unless the user set either, the program
// sets GOMP_SPINCOUNT to kSpinCount and restarts itself once with it (README "A busy machine").
//
// Why 10,000: libgomp's default spin (300,000 iterations) keeps a waiting thread on its core. Beside
// another process busy on one of the two cores, a 2-thread run then lost 9 % against a 1-thread run.
// With 10,000 it kept pace with the 1-thread run (1.00x), and lost at most 3 % on a quiet machine.
// OMP_WAIT_POLICY=passive also keeps pace when busy, but lost 4-15 % when quiet.

namespace agglofit::app {

inline constexpr const char* kSpinCount = "10000";

// Returns if a policy is set already, or if the restart fails (the run then goes on with libgomp's
// defaults); otherwise does not return.
void RestartWithWaitPolicy(char** argv);

}  // namespace agglofit::app
