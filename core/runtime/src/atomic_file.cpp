#include "loopfield/atomic_file.hpp"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <streambuf>
#include <system_error>
#include <vector>

#include "loopfield/error.hpp"
#include "platform/file_mapping.hpp"

namespace loopfield {
namespace {

/// FileError `e` of the write to `path`, saying that nothing was written and what is under the
/// name now: the file that was there before, untouched, or nothing.
[[noreturn]] void throw_not_written(const FileError& e, const std::string& path) {
    std::error_code ec;
    const bool existing = std::filesystem::exists(platform::fs_path(path), ec);
    throw FileError(std::string(e.what()) +
                        (existing ? "; not written (the file already there is unchanged)" : "; not written (no file created)"),
                    e.error_number());
}

platform::PendingFile create_beside(const std::string& path) {
    try {
        return platform::PendingFile::create_beside(path);
    } catch (const FileError& e) {
        throw_not_written(e, path);
    }
}

void commit(platform::PendingFile& file, const std::string& path) {
    try {
        file.commit();
    } catch (const FileError& e) {
        throw_not_written(e, path);
    }
}

/// A stream buffer over a PendingFile: 64 KiB buffered, seekable (OpenEXR seeks back to write its
/// offset table). A failed write throws FileError at once, which the ostream rethrows (its
/// exceptions() include badbit), so a writer stops at the first full-disk error, and the message
/// is the system's, not a stream's "write failed". Seeking never throws (OpenEXR asks tellp() in
/// a destructor): it returns -1. Either way the first failure is kept, and failure() makes sure
/// the file is not committed even if a writer swallowed the exception.
class PendingFileBuffer final : public std::streambuf {
public:
    explicit PendingFileBuffer(platform::PendingFile& file) : file_(file), buffer_(64 * 1024) {
        setp(buffer_.data(), buffer_.data() + buffer_.size());
    }

    /// The first write failure, or null.
    std::exception_ptr failure() const { return failure_; }

protected:
    int_type overflow(int_type c) override {
        drain();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }

    std::streamsize xsputn(const char* s, std::streamsize n) override {
        if (n >= std::streamsize(buffer_.size())) {  // large blocks (frames) go straight to the file
            drain();
            write(s, std::size_t(n));
            return n;
        }
        return std::streambuf::xsputn(s, n);
    }

    int sync() override {
        drain();
        return 0;
    }

    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode which) override {
        if (!(which & std::ios_base::out) || failure_) return pos_type(off_type(-1));
        try {
            drain();
        } catch (...) {  // kept in failure_
            return pos_type(off_type(-1));
        }
        int error = 0;
        const int whence = dir == std::ios_base::beg ? SEEK_SET : dir == std::ios_base::cur ? SEEK_CUR : SEEK_END;
        const std::int64_t at = file_.seek(std::int64_t(off), whence, error);
        return at < 0 ? pos_type(off_type(-1)) : pos_type(off_type(at));
    }

    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }

private:
    void drain() {
        const std::size_t n = std::size_t(pptr() - pbase());
        setp(buffer_.data(), buffer_.data() + buffer_.size());  // emptied even when the write fails
        if (n > 0) write(buffer_.data(), n);
    }

    void write(const char* data, std::size_t n) {
        if (failure_) std::rethrow_exception(failure_);  // nothing more after a failed write
        try {
            file_.write(data, n);
        } catch (const FileError& e) {
            try {
                throw_not_written(e, file_.target());
            } catch (...) {
                failure_ = std::current_exception();
                throw;
            }
        }
    }

    platform::PendingFile& file_;
    std::vector<char> buffer_;
    std::exception_ptr failure_;
};

}  // namespace

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
    platform::PendingFile file = create_beside(path);
    PendingFileBuffer buffer(file);
    std::ostream out(&buffer);
    out.exceptions(std::ios::badbit);
    write(out);
    if (!buffer.failure()) out.flush();
    if (buffer.failure()) std::rethrow_exception(buffer.failure());
    commit(file, path);
}

}  // namespace loopfield
