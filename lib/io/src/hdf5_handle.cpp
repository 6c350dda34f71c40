#include "hdf5_handle.hpp"

#include "hierface/core/error.hpp"

#include <algorithm>
#include <mutex>
#include <vector>

namespace hf::io::detail {

void silenceHdf5Errors()
{
    static std::once_flag once;
    std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

hid_t check(hid_t id, const std::string& file, const std::string& what)
{
    if (id < 0) throw FormatError(withPath(file, what));
    return id;
}

bool objectExists(hid_t file, const std::string& path)
{
    if (path.empty() || path == "/") return true;
    // H5Lexists fails (rather than returning false) when an intermediate
    // group is missing, so walk the path one link at a time.
    std::string prefix;
    size_t pos = 1;
    while (pos <= path.size()) {
        size_t next = path.find('/', pos);
        if (next == std::string::npos) next = path.size();
        prefix = path.substr(0, next);
        if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
        pos = next + 1;
    }
    return H5Oexists_by_name(file, path.c_str(), H5P_DEFAULT) > 0;
}

Handle float16Type()
{
    Handle t(H5Tcopy(H5T_IEEE_F32LE), H5Tclose);
    // Sign bit 15, exponent bits 10-14, mantissa bits 0-9, bias 15.
    if (H5Tset_fields(t, 15, 10, 5, 0, 10) < 0 || H5Tset_precision(t, 16) < 0 || H5Tset_size(t, 2) < 0 ||
        H5Tset_ebias(t, 15) < 0)
        throw FormatError("libhdf5 cannot describe a float16 type");
    return t;
}

bool isFloat16(hid_t type)
{
    if (H5Tget_class(type) != H5T_FLOAT || H5Tget_size(type) != 2 || H5Tget_order(type) != H5T_ORDER_LE) return false;
    size_t spos = 0, epos = 0, esize = 0, mpos = 0, msize = 0;
    if (H5Tget_fields(type, &spos, &epos, &esize, &mpos, &msize) < 0) return false;
    return spos == 15 && epos == 10 && esize == 5 && mpos == 0 && msize == 10 && H5Tget_ebias(type) == 15 &&
           H5Tget_norm(type) == H5T_NORM_IMPLIED;
}

void writeStringAttribute(hid_t file, const std::string& object, const std::string& name,
                          const std::string& value, const std::string& fileName)
{
    Handle obj(check(H5Oopen(file, object.c_str(), H5P_DEFAULT), fileName, "cannot open " + object),
               H5Oclose);
    if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
    // Fixed-length UTF-8, not variable-length: variable-length data lives in
    // HDF5's global heap, which has no checksum, and libhdf5 1.10 can hang
    // on a damaged one (found by fuzzing). h5py returns these as bytes.
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type, std::max<size_t>(1, value.size()));
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    H5Tset_cset(type, H5T_CSET_UTF8);
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attr(check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), fileName,
                      "cannot create attribute " + object + "@" + name),
                H5Aclose);
    const std::string padded = value.empty() ? std::string(1, '\0') : value;
    check(H5Awrite(attr, type, padded.data()), fileName, "cannot write attribute " + object + "@" + name);
}

std::string readStringAttribute(hid_t file, const std::string& object, const std::string& name,
                                const std::string& fileName)
{
    const std::string where = object + "@" + name;
    if (!objectExists(file, object) || H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) <= 0)
        throw FormatError(withPath(fileName, "attribute " + where + " is missing"));
    Handle attr(check(H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                      fileName, "cannot open attribute " + where),
                H5Aclose);
    Handle ftype(H5Aget_type(attr), H5Tclose);
    if (H5Tget_class(ftype) != H5T_STRING)
        throw FormatError(withPath(fileName, "attribute " + where + " is not a string"));
    if (H5Tis_variable_str(ftype) > 0)
        throw FormatError(withPath(fileName, "attribute " + where +
                                                 " is a variable-length string, which hierface never writes"));
    const size_t n = H5Tget_size(ftype);
    if (n == 0 || n > (size_t{1} << 20))
        throw FormatError(withPath(fileName, "attribute " + where + " has an implausible length (damaged file?)"));
    // Read the bytes as stored (same size, padding and character set, so
    // no conversion) and cut at the first NUL of the padding.
    std::vector<char> buf(n + 1, '\0');
    check(H5Aread(attr, ftype, buf.data()), fileName, "cannot read attribute " + where);
    return std::string(buf.data());
}

}  // namespace hf::io::detail
