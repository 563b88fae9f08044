// loopfield for Unity — the P/Invoke declarations of capi/include/loopfield.h, one to one.
// tests/capi/check_abi.py checks that every function of the header is declared here with
// the same name and number of parameters. Structs are [StructLayout(Sequential)] with the
// C field order, so they match the C layout on every 64-bit target Unity supports.
using System;
using System.Runtime.InteropServices;

namespace Loopfield
{
    public enum LfResult : int
    {
        Ok = 0,
        NullPointer = 1,
        InvalidArgument = 2,
        StructSize = 3,
        VersionMismatch = 4,
        BufferTooSmall = 5,
        OutOfRange = 6,
        Io = 7,
        InvalidAsset = 8,
        InvalidInput = 9,
        Cancelled = 10,
        Callback = 11,
        OutOfMemory = 12,
        Internal = 13,
    }

    public enum LfSchedule : int { Simple = 0, Crossfade = 1, Staggered = 2 }
    public enum LfFill : int { Zero = 0, Simple = 1, Nearest = 2, Blend = 3 }
    public enum LfOverlap : int { Average = 0, Smooth = 1 }
    public enum LfPhase : int { Linear = 0, Flow = 1 }
    public enum LfPlacement : int { Uniform = 0, Adaptive = 1 }
    public enum LfCodec : int { Raw = 0, Half = 1, Quant8 = 2, Quant16 = 3, Zfp3d = 4, Zfp4d = 5, Pred = 6 }
    public enum LfBorder : int { Clamp = 0, Zero = 1 }
    public enum LfBufferMode : int { Copy = 0, Borrow = 1 }

    [StructLayout(LayoutKind.Sequential)]
    public struct LfGrid
    {
        public int DimX, DimY, DimZ;
        public double OriginX, OriginY, OriginZ;
        public double VoxelSize;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct LfInputOptions
    {
        public uint Size;
        public double OriginX, OriginY, OriginZ;
        public double VoxelSize;
        public double Fps;
        public IntPtr Format;       // UTF-8 "npy", "exr", "vf", "fga", or zero: from the extension
        public int ExrTilesX;
        public int ExrSlices;
    }

    [UnmanagedFunctionPointer(CallingConvention.Cdecl)]
    public delegate int LfProgressFn(IntPtr userData, int done, int total);

    [UnmanagedFunctionPointer(CallingConvention.Cdecl)]
    public delegate int LfLoadFrameFn(IntPtr userData, int index, IntPtr output, ulong floatCount);

    [StructLayout(LayoutKind.Sequential)]
    public struct LfBakeOptions
    {
        public uint Size;
        public int Schedule;        // LfSchedule
        public int Loop;
        public int Start;
        public int Blend;
        public double Step;
        public IntPtr Flowline;     // double x, y, z per point
        public int FlowlineCount;
        public int Blocks;
        public int BlockSize;
        public int Fill;            // LfFill
        public int Threads;
        public IntPtr Progress;     // Marshal.GetFunctionPointerForDelegate(LfProgressFn), or zero
        public IntPtr UserData;
        public int Overlap;         // LfOverlap
        public int SeamBlend;       // frames, or -1 (LF_SEAM_BLEND_DEFAULT: 2K/3)
        public int KeepVariance;    // nonzero: seam blends keep the fluctuation's energy
        public int Project;         // nonzero: each looped frame made divergence-free
        public int Phase;           // LfPhase
        public int Placement;       // LfPlacement
        public int SearchStart;     // nonzero: the start whose blocks' frames match best across the loop
        public int LoopMin;         // both nonzero: K searched in [LoopMin, LoopMax]
        public int LoopMax;
        public int FlowlineAuto;    // nonzero: the flow line (and with BlockSize 0 the block size) picked from the input
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct LfEncodeOptions
    {
        public uint Size;
        public int Codec;           // LfCodec
        public double Tolerance;
        public int Brick;
        public int FramesPerGroup;
        public int Threads;
        public int ZstdLevel;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct LfBakePlanInfo
    {
        public uint Size;
        public int Loop;
        public int RequiredFrames;
        public int BlockCount;
        public ulong UncoveredVoxels;
        public ulong CoverGroups;
        public int Start;           // the first input frame read (searched or given)
        public double Step;         // staggered: the phase step, fitted or given
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct LfMetrics
    {
        public uint Size;
        public double SeamRatio;
        public int WorstStep;
        public double VoxelPeakRatio;
        public double EnergyRetention;
        public double FluctuationRetention;
        public double FluctuationRetentionWorst;
        public double DivergenceRatio;
        public double InputStepRmsMedian;
        // The loop's own artefacts apart from the input's drift; loop over input, 1 = as the input.
        public double SeamExcess;
        public double StepProminence;
        public double Detail;
        public double HighK;
        public double InputStepRmsMax;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct LfFieldOptions
    {
        public uint Size;
        public int Border;          // LfBorder
        public ulong CacheBytes;
    }

    [StructLayout(LayoutKind.Sequential)]
    public struct LfFieldInfo
    {
        public uint Size;
        public int FrameCount;
        public double Fps;
        public LfGrid Grid;
        public double BoundsMinX, BoundsMinY, BoundsMinZ;
        public double BoundsMaxX, BoundsMaxY, BoundsMaxZ;
        public int Codec;
        public double Tolerance;
        public double MaxSpeed;
        public double MaxRelError;
        public ulong AssetBytes;
        public ulong DenseBytes;
        public int Border;
    }

    /// <summary>An lf_field; released (one reference dropped) when the handle is disposed or finalised.</summary>
    public sealed class LfFieldHandle : SafeHandle
    {
        public LfFieldHandle() : base(IntPtr.Zero, true) { }
        public override bool IsInvalid => handle == IntPtr.Zero;
        protected override bool ReleaseHandle() => LoopfieldNative.lf_field_release(handle) == LfResult.Ok;
    }

    /// <summary>An lf_sequence; released when the handle is disposed or finalised.</summary>
    public sealed class LfSequenceHandle : SafeHandle
    {
        public LfSequenceHandle() : base(IntPtr.Zero, true) { }
        public override bool IsInvalid => handle == IntPtr.Zero;
        protected override bool ReleaseHandle() => LoopfieldNative.lf_sequence_release(handle) == LfResult.Ok;
    }

    public static class LoopfieldNative
    {
#if (UNITY_IOS || UNITY_WEBGL || UNITY_SWITCH || UNITY_PS4 || UNITY_PS5) && !UNITY_EDITOR
        const string Lib = "__Internal";   // statically linked into the player
#else
        const string Lib = "loopfield";    // libloopfield.so / loopfield.dll / libloopfield.dylib
#endif
        public const uint VersionMajor = 0, VersionMinor = 1, VersionPatch = 0;
        public const uint HeaderVersion = (VersionMajor << 22) | (VersionMinor << 12) | VersionPatch;

        // versions, results
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern uint lf_version();
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr lf_result_string(int result);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern IntPtr lf_last_error();

        // input frames
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_input_options_default(out LfInputOptions options);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sequence_open(uint headerVersion, [MarshalAs(UnmanagedType.LPUTF8Str)] string path,
                                                       ref LfInputOptions options, out LfSequenceHandle sequence);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sequence_from_memory(uint headerVersion, ref LfGrid grid, double fps, IntPtr data,
                                                              ulong floatCount, int frameCount, LfBufferMode bufferMode,
                                                              out LfSequenceHandle sequence);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sequence_from_callback(uint headerVersion, ref LfGrid grid, double fps, int frameCount,
                                                                LfLoadFrameFn load, IntPtr userData,
                                                                out LfSequenceHandle sequence);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sequence_from_field(LfFieldHandle field, out LfSequenceHandle sequence);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sequence_get_grid(LfSequenceHandle sequence, out LfGrid grid);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sequence_get_fps(LfSequenceHandle sequence, out double fps);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sequence_get_frame_count(LfSequenceHandle sequence, out int frameCount);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sequence_read_frame(LfSequenceHandle sequence, int index, IntPtr output, ulong floatCount);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sequence_save(LfSequenceHandle sequence, [MarshalAs(UnmanagedType.LPUTF8Str)] string path);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sequence_release(IntPtr sequence);

        // bake
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_bake_options_default(out LfBakeOptions options);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_encode_options_default(out LfEncodeOptions options);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_bake_plan(LfSequenceHandle input, ref LfBakeOptions options, ref LfBakePlanInfo info);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_bake(LfSequenceHandle input, ref LfBakeOptions options, ref LfEncodeOptions encode,
                                              out LfFieldHandle field);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_bake_to_sequence(LfSequenceHandle input, ref LfBakeOptions options,
                                                          out LfSequenceHandle looped);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_encode(LfSequenceHandle frames, ref LfEncodeOptions encode, out LfFieldHandle field);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_measure_loop(LfSequenceHandle loop, LfSequenceHandle input, int start, int count,
                                                      int periodic, ref LfMetrics metrics);

        // baked fields
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_options_default(out LfFieldOptions options);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_open(uint headerVersion, [MarshalAs(UnmanagedType.LPUTF8Str)] string path,
                                                    ref LfFieldOptions options, out LfFieldHandle field);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_open_memory(uint headerVersion, IntPtr data, ulong bytes, LfBufferMode bufferMode,
                                                           ref LfFieldOptions options, out LfFieldHandle field);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_save(LfFieldHandle field, [MarshalAs(UnmanagedType.LPUTF8Str)] string path);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_get_asset(LfFieldHandle field, out IntPtr data, out ulong bytes);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_get_info(LfFieldHandle field, ref LfFieldInfo info);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_get_provenance(LfFieldHandle field, out IntPtr json);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sample(LfFieldHandle field, double t, IntPtr xyz, IntPtr output);
        // The batch call: pass NativeArray pointers (NativeArrayUnsafeUtility.GetUnsafe[ReadOnly]Ptr) or pinned arrays.
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_sample_batch(LfFieldHandle field, double t, IntPtr xyz, ulong count, IntPtr output);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_decode_frame(LfFieldHandle field, int k, IntPtr output, ulong floatCount);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_decode_frame_half(LfFieldHandle field, int k, IntPtr output, ulong halfCount);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_retain(LfFieldHandle field);
        [DllImport(Lib, CallingConvention = CallingConvention.Cdecl)]
        public static extern LfResult lf_field_release(IntPtr field);

        /// <summary>Throws LoopfieldException with lf_last_error() unless r is Ok.</summary>
        public static void Check(LfResult r)
        {
            if (r != LfResult.Ok)
                throw new LoopfieldException(r, Marshal.PtrToStringUTF8(lf_last_error()));
        }
    }

    public sealed class LoopfieldException : Exception
    {
        public LfResult Result { get; }
        public LoopfieldException(LfResult result, string message) : base($"{result}: {message}") { Result = result; }
    }
}
