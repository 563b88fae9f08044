// Stand-ins for the few UnityEngine and Unity.Collections types that samples/unity/Runtime/Unity and
// Samples~ use, with Unity 2021.3's signatures, so that mcs type-checks that layer here (CMakeLists.txt).
// Not Unity: a wrong signature here hides a wrong call there; keep them to what the package calls.
using System;
namespace UnityEngine {
  public struct Vector3 { public float x, y, z; public Vector3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; }
    public static Vector3 operator +(Vector3 a, Vector3 b) => new Vector3(a.x + b.x, a.y + b.y, a.z + b.z);
    public static Vector3 operator -(Vector3 a, Vector3 b) => new Vector3(a.x - b.x, a.y - b.y, a.z - b.z);
    public static Vector3 operator *(Vector3 a, float d) => new Vector3(a.x * d, a.y * d, a.z * d);
    public float magnitude => (float)Math.Sqrt(x * x + y * y + z * z); public Vector3 normalized => this * (1 / magnitude); }
  public struct Vector3Int { public Vector3Int(int x, int y, int z) { } }
  public struct Color { public Color(float r, float g, float b, float a) { } }
  public struct Quaternion { public static Quaternion Euler(float x, float y, float z) => default(Quaternion); }
  public struct Bounds { public Bounds(Vector3 c, Vector3 s) { center = c; size = s; } public Vector3 center, size; public Vector3 min => center; }
  public struct Matrix4x4 { }
  public class Object { public string name; public static void Destroy(Object o) { } }
  public class Component : Object { public GameObject gameObject; public Transform transform; public T GetComponent<T>() => default(T); }
  public class Behaviour : Component { public bool enabled; }
  public class MonoBehaviour : Behaviour { }
  public class Transform : Component { public Vector3 position; public Quaternion localRotation; public Matrix4x4 localToWorldMatrix;
    public void SetParent(Transform p, bool w) { } public Vector3 TransformPoint(Vector3 p) => p; public void LookAt(Vector3 p) { } }
  public class GameObject : Object { public GameObject(string n) { } public Transform transform; public void SetActive(bool a) { }
    public T AddComponent<T>() where T : Component => default(T); public T GetComponent<T>() => default(T); }
  public class TextAsset : Object { public byte[] bytes; }
  public class Shader : Object { public static Shader Find(string n) => null; public static void SetGlobalTexture(string n, Texture t) { } }
  public class Material : Object { public Material(Shader s) { } public Color color; public void SetTexture(string n, Texture t) { } }
  public enum TextureFormat { RGBAFloat = 20, RGBAHalf = 17 }
  public enum TextureWrapMode { Repeat, Clamp }
  public class Texture : Object { public TextureWrapMode wrapMode { get; set; } }
  public class Texture3D : Texture { public Texture3D(int w, int h, int d, TextureFormat f, bool mip) { }
    public void SetPixelData<T>(T[] data, int mip, int sourceOffset = 0) { } public void Apply(bool mip) { } }
  public class Camera : Behaviour { public static Camera main; public float nearClipPlane, farClipPlane; }
  public enum ParticleSystemSimulationSpace { Local, World, Custom }
  public enum ParticleSystemStopBehavior { StopEmittingAndClear, StopEmitting }
  public enum ParticleSystemShapeType { Sphere, Box }
  public struct MinMaxCurve { public static implicit operator MinMaxCurve(float v) => default(MinMaxCurve); }
  public class Renderer : Component { public Material sharedMaterial; }
  public class ParticleSystemRenderer : Renderer { }
  public class ParticleSystem : Component {
    public struct Particle { public Vector3 position { get; set; } public Vector3 velocity { get; set; } }
    public struct MainModule { public int maxParticles { get; set; } public MinMaxCurve startLifetime { get; set; } public MinMaxCurve startSpeed { get; set; }
      public MinMaxCurve startSize { get; set; } public ParticleSystemSimulationSpace simulationSpace { get; set; } }
    public struct EmissionModule { public MinMaxCurve rateOverTime { get; set; } }
    public struct ShapeModule { public ParticleSystemShapeType shapeType { get; set; } public Vector3 position { get; set; } public Vector3 scale { get; set; } }
    public MainModule main => default(MainModule); public EmissionModule emission => default(EmissionModule); public ShapeModule shape => default(ShapeModule);
    public int GetParticles(Particle[] p) => 0; public void SetParticles(Particle[] p, int n) { }
    public void Stop(bool c, ParticleSystemStopBehavior b) { } public void Play() { } }
  public static class Time { public static double timeAsDouble => 0; }
  public static class Application { public static string streamingAssetsPath => ""; }
  public static class Debug { public static void LogException(Exception e, Object o) { } public static void LogError(object m, Object o) { }
    public static void Log(object m, Object o) { } public static void LogWarning(object m) { } }
  public static class Gizmos { public static Matrix4x4 matrix { get; set; } public static Color color { get; set; } public static void DrawWireCube(Vector3 c, Vector3 s) { } }
  public class TooltipAttribute : Attribute { public TooltipAttribute(string t) { } }
  public class RequireComponent : Attribute { public RequireComponent(Type t) { } }
  public class DisallowMultipleComponent : Attribute { }
  public class AddComponentMenu : Attribute { public AddComponentMenu(string m) { } }
}
namespace Unity.Collections {
  public enum Allocator { Temp, Persistent }
  public struct NativeArray<T> : IDisposable where T : struct { public NativeArray(int n, Allocator a) { Length = n; } public int Length { get; }
    public bool IsCreated => true; public void Dispose() { } public T this[int i] { get => default(T); set { } } public NativeArray<T> GetSubArray(int s, int n) => this; }
}
namespace Unity.Collections.LowLevel.Unsafe {
  public static unsafe class NativeArrayUnsafeUtility { public static void* GetUnsafePtr<T>(Unity.Collections.NativeArray<T> a) where T : struct => null;
    public static void* GetUnsafeReadOnlyPtr<T>(Unity.Collections.NativeArray<T> a) where T : struct => null; }
}
