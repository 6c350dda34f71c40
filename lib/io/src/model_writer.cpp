// The HDF5 back-end of ModelWriter (in the libhierface-hdf5.so module).
#include "hdf5_handle.hpp"
#include "hierface/io/half_float.hpp"
#include "hierface/core/error.hpp"
#include "hierface/io/model_file.hpp"
#include "model_backend.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <random>
#include <sstream>

namespace fsys = std::filesystem;

namespace hf::io::detail {

namespace {

// How writers open files: the 1.8+ format (checksummed metadata, see
// docs/file-formats.md), and every allocation of 1 KiB or more (the data
// of any sizeable dataset) aligned to 64 bytes, so readers can use float
// and int8 tables in place in a mapping of the file (io/table.hpp).
Handle writerAccess()
{
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST);
    H5Pset_alignment(fapl, 1024, 64);
    return fapl;
}


std::string newModelId()
{
    // 64 random bits as 16 hex digits: enough to tell two builds apart in
    // the caps of a pipeline (model-id) without any central registry.
    std::random_device rd;
    std::mt19937_64 gen((static_cast<std::uint64_t>(rd()) << 32) ^ rd());
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(gen()));
    return buf;
}

std::string timestampUtc()
{
    std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
    return buf;
}

std::string parentOf(const std::string& path)
{
    const auto slash = path.rfind('/');
    return slash == 0 || slash == std::string::npos ? "/" : path.substr(0, slash);
}

std::string tempPathFor(const std::string& target)
{
    std::random_device rd;
    std::ostringstream s;
    s << target << ".tmp-" << ::getpid() << '-' << std::hex << rd();
    return s.str();
}

class Hdf5Writer final : public WriterBackend {
public:
    Hdf5Writer(const std::string& target, const std::string& modelId)
        : target(target), tmp(tempPathFor(target)), modelId_(modelId)
    {
    }
    ~Hdf5Writer() override
    {
        file.reset();
        if (!committed && !tmp.empty()) {
            std::error_code ec;
            fsys::remove(tmp, ec);
        }
    }

    void resetGroup(const std::string& group) override;
    void writeMatrix(const std::string& path, const Eigen::MatrixXd& m, bool asFloat32) override;
    void writeVector(const std::string& path, const Eigen::VectorXd& v, bool asFloat32) override;
    void writeIntVector(const std::string& path, const std::vector<int>& v) override;
    void writeInt8Matrix(const std::string& path, const Int8Rows& m) override;
    void writeFloat16Matrix(const std::string& path, const Eigen::MatrixXf& m) override;
    void copyGroup(const std::string& sourceFile, const std::string& group) override;
    void setAttribute(const std::string& object, const std::string& name, const std::string& value) override;
    void setAttribute(const std::string& object, const std::string& name, double value) override;
    void setAttribute(const std::string& object, const std::string& name, std::int64_t value) override;
    const std::string& modelId() const override { return modelId_; }
    void commit() override;

    std::string target;
    std::string tmp;
    std::string modelId_;
    Handle file;
    bool committed = false;

    void ensureGroup(const std::string& group)
    {
        if (objectExists(file, group)) return;
        Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
        H5Pset_create_intermediate_group(lcpl, 1);
        Handle g(check(H5Gcreate2(file, group.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT), target,
                       "cannot create group " + group),
                 H5Gclose);
    }

    void removeIfPresent(const std::string& path)
    {
        if (objectExists(file, path))
            check(H5Ldelete(file, path.c_str(), H5P_DEFAULT), target, "cannot replace " + path);
    }

    // Writes a row-major array of doubles with the given shape.
    void writeArray(const std::string& path, const std::vector<hsize_t>& dims, const double* rowMajor,
                    bool asFloat32)
    {
        ensureGroup(parentOf(path));
        removeIfPresent(path);
        Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
        const hid_t fileType = asFloat32 ? H5T_IEEE_F32LE : H5T_IEEE_F64LE;
        Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
        hsize_t total = 1;
        for (auto d : dims) total *= d;
        // Large double arrays are chunked and compressed; float32 arrays (texture
        // bases, colour-table coefficients) stay contiguous: that data is
        // noise-like (deflate saved about 3 % on a GRID model) and inflating it
        // tripled the load time.
        if (!asFloat32 && total >= 65536 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
            std::vector<hsize_t> chunk(dims);
            if (chunk.size() == 2) chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], 262144 / std::max<hsize_t>(1, dims[1])));
            else chunk[0] = std::min<hsize_t>(dims[0], 262144);
            H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data());
            H5Pset_deflate(dcpl, 4);
        }
        Handle ds(check(H5Dcreate2(file, path.c_str(), fileType, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                        target, "cannot create dataset " + path),
                  H5Dclose);
        if (total > 0)
            check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, rowMajor), target,
                  "cannot write dataset " + path);
    }

    Handle openObject(const std::string& object)
    {
        if (!objectExists(file, object)) ensureGroup(object);
        return Handle(check(H5Oopen(file, object.c_str(), H5P_DEFAULT), target, "cannot open " + object),
                      H5Oclose);
    }

    void writeScalarAttribute(const std::string& object, const std::string& name, hid_t type,
                              const void* value)
    {
        Handle obj = openObject(object);
        if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
        Handle space(H5Screate(H5S_SCALAR), H5Sclose);
        Handle attr(check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), target,
                          "cannot create attribute " + object + "@" + name),
                    H5Aclose);
        check(H5Awrite(attr, type, value), target, "cannot write attribute " + object + "@" + name);
    }
};

}  // namespace

std::unique_ptr<WriterBackend> createHdf5Writer(const std::string& path, const std::string& modelId)
{
    silenceHdf5Errors();
    auto impl = std::make_unique<Hdf5Writer>(path, modelId.empty() ? newModelId() : modelId);
    // The 1.8+ file format: superblock v2 and v2 object headers carry
    // checksums, so a damaged file is refused by the checksum check instead
    // of being parsed (libhdf5 1.10 can crash on corrupt v0/v1 metadata —
    // found by fuzzing; see ModelReader).
    Handle fapl = writerAccess();
    const hid_t f = H5Fcreate(impl->tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    if (f < 0) throw IoError(withPath(path, "cannot create model file (is the folder writable?)"));
    impl->file = Handle(f, H5Fclose);
    writeStringAttribute(f, "/", "magic", kModelMagic, path);
    const std::int64_t version = kModelFormatVersion;
    impl->writeScalarAttribute("/", "format_version", H5T_NATIVE_INT64, &version);
    writeStringAttribute(f, "/", "model_id", impl->modelId(), path);
    writeStringAttribute(f, "/", "created", timestampUtc(), path);
    return impl;
}

std::unique_ptr<WriterBackend> updateHdf5Writer(const std::string& path)
{
    // Validate first: we refuse to modify a file that is not ours.
    auto impl = std::make_unique<Hdf5Writer>(path, openHdf5Reader(path)->modelId());
    std::error_code ec;
    fsys::copy_file(path, impl->tmp, fsys::copy_options::overwrite_existing, ec);
    if (ec) throw IoError(withPath(path, "cannot copy model for update: " + ec.message()));
    const Handle fapl = writerAccess();
    const hid_t f = H5Fopen(impl->tmp.c_str(), H5F_ACC_RDWR, fapl);
    if (f < 0) throw IoError(withPath(path, "cannot open model file for update"));
    impl->file = Handle(f, H5Fclose);
    writeStringAttribute(f, "/", "modified", timestampUtc(), path);
    return impl;
}

void Hdf5Writer::resetGroup(const std::string& group)
{
    removeIfPresent(group);
    ensureGroup(group);
}

void Hdf5Writer::writeMatrix(const std::string& path, const Eigen::MatrixXd& m, bool asFloat32)
{
    // HDF5 is row-major: store the rows of m as rows so h5py sees shape (rows, cols).
    const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rm = m;
    writeArray(path, {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())}, rm.data(),
                      asFloat32);
}

void Hdf5Writer::writeVector(const std::string& path, const Eigen::VectorXd& v, bool asFloat32)
{
    writeArray(path, {static_cast<hsize_t>(v.size())}, v.data(), asFloat32);
}

void Hdf5Writer::writeIntVector(const std::string& path, const std::vector<int>& v)
{
    ensureGroup(parentOf(path));
    removeIfPresent(path);
    const hsize_t n = v.size();
    Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    Handle ds(check(H5Dcreate2(file, path.c_str(), H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT,
                               H5P_DEFAULT),
                    target, "cannot create dataset " + path),
              H5Dclose);
    if (n > 0)
        check(H5Dwrite(ds, H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), target,
              "cannot write dataset " + path);
}

void Hdf5Writer::writeInt8Matrix(const std::string& path, const Int8Rows& m)
{
    ensureGroup(parentOf(path));
    removeIfPresent(path);
    const hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
    Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
    Handle ds(check(H5Dcreate2(file, path.c_str(), H5T_STD_I8LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), target,
                    "cannot create dataset " + path),
              H5Dclose);
    if (m.size() > 0)
        check(H5Dwrite(ds, H5T_NATIVE_SCHAR, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.data()), target,
              "cannot write dataset " + path);
}

void Hdf5Writer::writeFloat16Matrix(const std::string& path, const Eigen::MatrixXf& m)
{
    ensureGroup(parentOf(path));
    removeIfPresent(path);
    const hsize_t dims[2] = {static_cast<hsize_t>(m.rows()), static_cast<hsize_t>(m.cols())};
    Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
    const Handle half = float16Type();
    Handle ds(check(H5Dcreate2(file, path.c_str(), half, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), target,
                    "cannot create dataset " + path),
              H5Dclose);
    if (m.size() == 0) return;
    // Rounded here (half_float.hpp), written without libhdf5 conversion.
    std::vector<std::uint16_t> rowMajor(static_cast<size_t>(m.size()));
    for (Eigen::Index r = 0; r < m.rows(); ++r)
        for (Eigen::Index c = 0; c < m.cols(); ++c) rowMajor[static_cast<size_t>(r * m.cols() + c)] = floatToHalf(m(r, c));
    check(H5Dwrite(ds, half, H5S_ALL, H5S_ALL, H5P_DEFAULT, rowMajor.data()), target, "cannot write dataset " + path);
}

void Hdf5Writer::copyGroup(const std::string& sourceFile, const std::string& group)
{
    // Validated as ours first, like update().
    openHdf5Reader(sourceFile);
    const hid_t sf = H5Fopen(sourceFile.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (sf < 0) throw IoError(withPath(sourceFile, "cannot open the model file to copy " + group + " from"));
    const Handle source(sf, H5Fclose);
    ensureGroup(parentOf(group));
    removeIfPresent(group);
    check(H5Ocopy(source, group.c_str(), file, group.c_str(), H5P_DEFAULT, H5P_DEFAULT), target,
          "cannot copy " + group + " from " + sourceFile);
}

void Hdf5Writer::setAttribute(const std::string& object, const std::string& name, const std::string& value)
{
    openObject(object);
    writeStringAttribute(file, object, name, value, target);
}

void Hdf5Writer::setAttribute(const std::string& object, const std::string& name, double value)
{
    writeScalarAttribute(object, name, H5T_NATIVE_DOUBLE, &value);
}

void Hdf5Writer::setAttribute(const std::string& object, const std::string& name, std::int64_t value)
{
    writeScalarAttribute(object, name, H5T_NATIVE_INT64, &value);
}

void Hdf5Writer::commit()
{
    if (committed) throw InvalidArgument("model writer for " + target + " already committed");
    if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0)
        throw IoError(withPath(target, "cannot flush model file (disk full?)"));
    file.reset();
    if (std::rename(tmp.c_str(), target.c_str()) != 0)
        throw IoError(withPath(target, std::string("cannot replace model file: ") + std::strerror(errno)));
    committed = true;
}

}  // namespace hf::io::detail
