// loopfield for .NET — every lf_result other than LF_OK as an exception.
using System;
using System.IO;

namespace Loopfield
{
    /// <summary>What every exception made from an lf_result carries. LoopfieldIOException derives from
    /// IOException rather than LoopfieldException, so catch this interface to catch both:
    /// <c>catch (Exception e) when (e is ILoopfieldError)</c>.</summary>
    public interface ILoopfieldError
    {
        /// <summary>The lf_result the call returned.</summary>
        ResultCode Code { get; }
        /// <summary>lf_last_error() right after the call: the library's own detail.</summary>
        string NativeMessage { get; }
    }

    /// <summary>A call into the library failed. Code says how; NativeMessage is the library's text.
    /// LF_ERROR_INVALID_ASSET is the subclass LoopfieldInvalidAssetException, LF_ERROR_IO is
    /// LoopfieldIOException (an IOException).</summary>
    public class LoopfieldException : Exception, ILoopfieldError
    {
        public ResultCode Code { get; }
        public string NativeMessage { get; }

        public LoopfieldException(ResultCode code, string nativeMessage)
            : base(Format(code, nativeMessage))
        {
            Code = code;
            NativeMessage = nativeMessage ?? "";
        }

        /// <summary>"LF_ERROR_IO: message" (the name from lf_result_string).</summary>
        internal static string Format(ResultCode code, string nativeMessage)
        {
            string name;
            try { name = Library.ResultName(code); }
            catch (Exception) { name = code.ToString(); }  // the library itself could not be loaded
            return string.IsNullOrEmpty(nativeMessage) ? name : name + ": " + nativeMessage;
        }

        /// <summary>The exception for a failed call's result and message.</summary>
        public static Exception FromResult(ResultCode code, string nativeMessage)
        {
            switch (code)
            {
                case ResultCode.Io: return new LoopfieldIOException(nativeMessage);
                case ResultCode.InvalidAsset: return new LoopfieldInvalidAssetException(nativeMessage);
                default: return new LoopfieldException(code, nativeMessage);
            }
        }
    }

    /// <summary>LF_ERROR_INVALID_ASSET: an .lfld image is truncated, corrupt or of another format.</summary>
    public sealed class LoopfieldInvalidAssetException : LoopfieldException
    {
        public LoopfieldInvalidAssetException(string nativeMessage) : base(ResultCode.InvalidAsset, nativeMessage) { }
    }

    /// <summary>LF_ERROR_IO: a file could not be read or written (the message gives the system's reason).</summary>
    public sealed class LoopfieldIOException : IOException, ILoopfieldError
    {
        public ResultCode Code => ResultCode.Io;
        public string NativeMessage { get; }

        public LoopfieldIOException(string nativeMessage)
            : base(LoopfieldException.Format(ResultCode.Io, nativeMessage))
        {
            NativeMessage = nativeMessage ?? "";
        }
    }
}
