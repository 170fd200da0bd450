# Third-party packages, all from Debian 12 (scripts/install_deps.sh installs them).
# The same list is replayed by dishloadConfig.cmake for consumers of the installed static library.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# Debian's PCLConfig drags in VTK, whose exported targets reference MPI::MPI_C.
find_package(MPI COMPONENTS C)
set(DISHLOAD_PCL_COMPONENTS common io kdtree search features filters registration sample_consensus segmentation)
find_package(PCL 1.10 REQUIRED COMPONENTS ${DISHLOAD_PCL_COMPONENTS})
find_package(fcl 0.6 REQUIRED)
find_package(ccd REQUIRED)
find_package(assimp REQUIRED)
find_package(urdfdom REQUIRED)
