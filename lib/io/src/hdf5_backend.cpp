// The HDF5 back-end module's entry point: the factories libhierface calls
// through model_backend.hpp's Backend table.
#include "model_backend.hpp"

extern "C" __attribute__((visibility("default"))) const hf::io::detail::Backend* hf_io_hdf5_backend()
{
    using namespace hf::io::detail;
    static const Backend table{kBackendInterface, &openHdf5Reader, &createHdf5Writer, &updateHdf5Writer};
    return &table;
}
