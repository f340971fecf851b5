# interface: marker chains advected with CVODE, remeshing, extraction from a configuration.
granmix_module(interface DEPS granmix_continuum granmix_sundials GSL::gsl)
