// loopfield for .NET — the native library's version and result names.
using System;

namespace Loopfield
{
    public static class Library
    {
        /// <summary>The loaded library's version (lf_version). Throws DllNotFoundException when the
        /// native library cannot be found.</summary>
        public static Version Version => Decode(Native.lf_version());

        /// <summary>The version of the header these bindings follow (LF_HEADER_VERSION).</summary>
        public static Version HeaderVersion => Decode(Native.HeaderVersion);

        /// <summary>"LF_OK", "LF_ERROR_IO", ... (lf_result_string).</summary>
        public static string ResultName(ResultCode code) => Utf8.Decode(Native.lf_result_string((int)code));

        /// <summary>This thread's message for its most recent lf_* call ("" after a success).</summary>
        public static string LastError => Utf8.Decode(Native.lf_last_error());

        static Version Decode(uint v) => new Version((int)(v >> 22), (int)((v >> 12) & 0x3ff), (int)(v & 0xfff));
    }
}
