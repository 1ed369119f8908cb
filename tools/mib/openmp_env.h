// The OpenMP setting the training commands need on shared CPUs.
//
// libgomp's threads spin while they wait for work by default. When another process keeps a core
// busy, a spinning thread holds its core while the thread it waits for cannot run, and two-thread
// training collapses (376 against 2,350 samples/s measured on a 2-core machine next to a
// compiler; docs/training.md). OMP_WAIT_POLICY=PASSIVE makes them sleep instead and costs nothing
// measurable on an idle machine. libgomp reads it once, when it loads, so it cannot be set from
// inside the process: the commands re-execute themselves with it.
#ifndef MIB_TOOLS_MIB_OPENMP_ENV_H_
#define MIB_TOOLS_MIB_OPENMP_ENV_H_

namespace mib::cli {

// Unless OMP_WAIT_POLICY is set (the user's choice wins), sets it to PASSIVE and re-executes this
// program with the same arguments; returns only when it was set already or re-executing failed.
void ensure_passive_openmp_waits();

}  // namespace mib::cli

#endif  // MIB_TOOLS_MIB_OPENMP_ENV_H_
