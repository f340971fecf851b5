# interface: marker chains advected with CVODE, remeshing, the model run and its work-precision.
granmix_module(interface DEPS granmix_continuum granmix_common granmix_sundials GSL::gsl)
