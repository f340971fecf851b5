# compare: DEM against model. Amplitude curves, the model started from a measured interface, the
# least-squares fit of its parameters, and the comparison's CSV files.
granmix_module(compare DEPS granmix_analysis granmix_interface granmix_continuum granmix_particles granmix_common GSL::gsl Eigen3::Eigen)
