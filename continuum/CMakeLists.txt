# continuum: kinematic velocity field, shear protocols, coarse-grained fields from particles and the
# interface measured on them. It reads particles/configuration.hpp, a header-only value type, and
# links no DEM code.
granmix_module(continuum DEPS granmix_common GSL::gsl)
