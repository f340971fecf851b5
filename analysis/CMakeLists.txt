# analysis: FFTW spectra, GSL growth fits, Eigen profile fits, stripes, g(r), phases, work-precision.
granmix_module(analysis DEPS granmix_continuum granmix_common granmix_fftw GSL::gsl Eigen3::Eigen)
