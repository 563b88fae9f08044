// loopfield for Unity — Vector3, Bounds and NativeArray on top of the plain bindings (Runtime/Core).
using System;
using System.Runtime.InteropServices;
using Unity.Collections;
using Unity.Collections.LowLevel.Unsafe;
using UnityEngine;

namespace Loopfield
{
    /// <summary>
    /// Unity types for Field and Sampler (both are VelocitySources). The field's world space is
    /// whatever space the caller samples in: LoopfieldParticles uses its object's local space.
    /// A Field may be sampled from any number of threads at once; a Sampler from one at a time.
    /// </summary>
    public static unsafe class LoopfieldUnity
    {
        /// <summary>The velocity at one point, t in frames (seconds * Fps, any value: it loops).</summary>
        public static Vector3 Sample(this VelocitySource source, double t, Vector3 point)
        {
            Vector3 velocity;
            source.Sample(t, (float*)&point, (float*)&velocity);
            return velocity;
        }

        /// <summary>Every point at one time, one call into the library, on the arrays' own memory (no
        /// copy, no allocation). velocities must be at least as long as points.</summary>
        public static void SampleBatch(this VelocitySource source, double t, NativeArray<Vector3> points,
                                       NativeArray<Vector3> velocities)
        {
            if (velocities.Length < points.Length)
                throw new ArgumentException($"holds {velocities.Length} vectors, {points.Length} needed", nameof(velocities));
            if (points.Length == 0) return;
            source.SampleBatch(t, (float*)NativeArrayUnsafeUtility.GetUnsafeReadOnlyPtr(points), points.Length,
                               (float*)NativeArrayUnsafeUtility.GetUnsafePtr(velocities));
        }

        /// <summary>As the NativeArray batch, on spans of Vector3 (arrays, stackalloc, slices).</summary>
        public static void SampleBatch(this VelocitySource source, double t, ReadOnlySpan<Vector3> points,
                                       Span<Vector3> velocities)
        {
            source.SampleBatch(t, MemoryMarshal.Cast<Vector3, float>(points), MemoryMarshal.Cast<Vector3, float>(velocities));
        }

        public static void SampleBatch(this VelocitySource source, double t, Vector3[] points, Vector3[] velocities)
        {
            if (points == null) throw new ArgumentNullException(nameof(points));
            if (velocities == null) throw new ArgumentNullException(nameof(velocities));
            source.SampleBatch(t, new ReadOnlySpan<Vector3>(points), new Span<Vector3>(velocities));
        }

        /// <summary>t in frames for a time in seconds.</summary>
        public static double FrameTime(this VelocitySource source, double seconds) => seconds * source.Info.Fps;

        /// <summary>The domain box.</summary>
        public static Bounds GetBounds(this VelocitySource source) => source.Info.GetBounds();

        public static Bounds GetBounds(this FieldMetadata info)
        {
            Vector3 min = ToVector3(info.BoundsMin), max = ToVector3(info.BoundsMax);
            return new Bounds((min + max) * 0.5f, max - min);
        }

        /// <summary>Voxel counts along x, y, z (e.g. a Texture3D's size).</summary>
        public static Vector3Int Dimensions(this Grid grid) => new Vector3Int(grid.Nx, grid.Ny, grid.Nz);

        public static Vector3 ToVector3(this (double X, double Y, double Z) v) => new Vector3((float)v.X, (float)v.Y, (float)v.Z);

        /// <summary>Frame k, 3 floats per voxel (x fastest), e.g. for Texture3D.SetPixelData after
        /// expanding to RGBA; rgb.Length >= Grid.FloatsPerFrame.</summary>
        public static void DecodeFrame(this Field field, int k, NativeArray<float> rgb)
        {
            field.DecodeFrame(k, (float*)NativeArrayUnsafeUtility.GetUnsafePtr(rgb), rgb.Length);
        }

        /// <summary>Frame k as float16 bits, 3 per voxel; rgb.Length >= Grid.FloatsPerFrame.</summary>
        public static void DecodeFrameHalf(this Field field, int k, NativeArray<ushort> rgb)
        {
            field.DecodeFrameHalf(k, (ushort*)NativeArrayUnsafeUtility.GetUnsafePtr(rgb), rgb.Length);
        }

        /// <summary>The same through a FramePlayer (Field.CreatePlayer), for a Texture3D that streams
        /// the loop frame after frame: each frame in order then decodes little more than itself.</summary>
        public static void DecodeFrame(this FramePlayer player, int k, NativeArray<float> rgb)
        {
            player.DecodeFrame(k, (float*)NativeArrayUnsafeUtility.GetUnsafePtr(rgb), rgb.Length);
        }

        public static void DecodeFrameHalf(this FramePlayer player, int k, NativeArray<ushort> rgb)
        {
            player.DecodeFrameHalf(k, (ushort*)NativeArrayUnsafeUtility.GetUnsafePtr(rgb), rgb.Length);
        }

        /// <summary>Opens a field from a TextAsset's bytes (an .lfld file renamed .bytes): works on every
        /// platform, including those whose StreamingAssets are no files (Android, WebGL).</summary>
        public static Field OpenField(TextAsset asset, FieldOptions options = null)
        {
            if (asset == null) throw new ArgumentNullException(nameof(asset));
            return Field.FromBytes(asset.bytes, options);
        }
    }
}
