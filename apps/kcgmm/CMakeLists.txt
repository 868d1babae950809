# The kcgmm command line.
