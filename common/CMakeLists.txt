# common: what every module may use and that needs no other granmix module (atomic file writes).
granmix_module(common)
