// How many threads the matrix products may use. oneDNN here runs on OpenMP; on this 2-core machine a parallel
// product only pays when it is large: for small ones the fork/join costs more than it saves, and when other
// processes compete for the cores a descheduled worker stalls the whole product (measured: 100x slower).
#pragma once

namespace surf::nn {

// Upper bound on threads per product. Default: the SURF_NN_THREADS environment variable if set, else all
// hardware threads. Affects products whose primitives are created afterwards (nets built later, new batch
// sizes).
void set_max_threads(int threads);
int max_threads();

// Products below this many FLOP (2*m*n*k) run on one thread. Default: SURF_NN_PARALLEL_MIN_MFLOP (in MFLOP)
// if set, else 256 MFLOP: the 1024-wide SAC layers at batch 1024 (2.1 GFLOP) and reward-net layers at batches
// of thousands run on all threads; the 256-wide SAC layers at batch <= 512 (<= 67 MFLOP) run on one.
void set_parallel_min_flops(double flops);
double parallel_min_flops();

}  // namespace surf::nn
