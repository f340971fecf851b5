# particles: the DEM. Depends on no other granmix module.
granmix_module(particles DEPS OpenMP::OpenMP_CXX granmix_random123)
