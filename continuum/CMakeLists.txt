# continuum: kinematic velocity field, shear protocols, coarse-grained fields from particles.
granmix_module(continuum DEPS granmix_particles GSL::gsl)
