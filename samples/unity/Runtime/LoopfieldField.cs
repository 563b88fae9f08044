// loopfield for Unity — a baked field: open an .lfld asset, sample it in batches.
using System;
using System.Runtime.InteropServices;
using Unity.Collections;
using Unity.Collections.LowLevel.Unsafe;
using UnityEngine;

namespace Loopfield
{
    /// <summary>
    /// A baked, looping velocity field. Immutable: Sample may be called from any number of
    /// threads (jobs) at once. Time is in frames (seconds * Fps), taken modulo FrameCount.
    /// </summary>
    public sealed class LoopfieldField : IDisposable
    {
        readonly LfFieldHandle handle;
        public LfFieldInfo Info { get; }

        LoopfieldField(LfFieldHandle handle)
        {
            this.handle = handle;
            var info = new LfFieldInfo { Size = (uint)Marshal.SizeOf<LfFieldInfo>() };
            LoopfieldNative.Check(LoopfieldNative.lf_field_get_info(handle, ref info));
            Info = info;
        }

        public static LoopfieldField Open(string path, LfBorder border = LfBorder.Clamp)
        {
            LoopfieldNative.Check(LoopfieldNative.lf_field_options_default(out var options));
            options.Border = (int)border;
            LoopfieldNative.Check(LoopfieldNative.lf_field_open(LoopfieldNative.HeaderVersion, path, ref options, out var h));
            return new LoopfieldField(h);
        }

        /// <summary>From an asset's bytes (e.g. a TextAsset); the bytes are copied.</summary>
        public static unsafe LoopfieldField FromBytes(byte[] bytes, LfBorder border = LfBorder.Clamp)
        {
            LoopfieldNative.Check(LoopfieldNative.lf_field_options_default(out var options));
            options.Border = (int)border;
            fixed (byte* p = bytes)
            {
                LoopfieldNative.Check(LoopfieldNative.lf_field_open_memory(LoopfieldNative.HeaderVersion, (IntPtr)p,
                    (ulong)bytes.Length, LfBufferMode.Copy, ref options, out var h));
                return new LoopfieldField(h);
            }
        }

        public int FrameCount => Info.FrameCount;
        public double Fps => Info.Fps;
        public Bounds Bounds
        {
            get
            {
                var min = new Vector3((float)Info.BoundsMinX, (float)Info.BoundsMinY, (float)Info.BoundsMinZ);
                var max = new Vector3((float)Info.BoundsMaxX, (float)Info.BoundsMaxY, (float)Info.BoundsMaxZ);
                return new Bounds((min + max) * 0.5f, max - min);
            }
        }

        public unsafe Vector3 Sample(double frameTime, Vector3 point)
        {
            Vector3 v;
            LoopfieldNative.Check(LoopfieldNative.lf_sample(handle, frameTime, (IntPtr)(&point), (IntPtr)(&v)));
            return v;
        }

        /// <summary>One crossing of the ABI per call: velocities of every point at one time.</summary>
        public unsafe void SampleBatch(double frameTime, NativeArray<Vector3> points, NativeArray<Vector3> velocities)
        {
            if (velocities.Length < points.Length)
                throw new ArgumentException($"velocities holds {velocities.Length} vectors, {points.Length} needed");
            LoopfieldNative.Check(LoopfieldNative.lf_sample_batch(handle, frameTime,
                (IntPtr)NativeArrayUnsafeUtility.GetUnsafeReadOnlyPtr(points), (ulong)points.Length,
                (IntPtr)NativeArrayUnsafeUtility.GetUnsafePtr(velocities)));
        }

        /// <summary>Frame k, 3 floats per voxel (x fastest), e.g. for a Texture3D; rgb.Length >= 3 * voxels.</summary>
        public unsafe void DecodeFrame(int k, NativeArray<float> rgb)
        {
            LoopfieldNative.Check(LoopfieldNative.lf_field_decode_frame(handle, k,
                (IntPtr)NativeArrayUnsafeUtility.GetUnsafePtr(rgb), (ulong)rgb.Length));
        }

        public void Dispose() => handle.Dispose();
    }
}
