# LoopFieldParticles: particles emitted at a point and carried by a baked loop, to see the loop move.
# One MultiMesh holds every particle; each frame their positions go through LoopField.sample_batch in
# one call (RK2, midpoint), and a particle that leaves the field's box or grows older than its
# lifetime starts again at the emitter. Colour follows speed, from `slow_colour` to `fast_colour`.
# Deterministic: the same properties give the same particles (a seeded RandomNumberGenerator), and
# `time_frames` can be set directly to show the loop at a chosen instant (the render test does).
extends MultiMeshInstance

const LoopField = preload("res://addons/loopfield/loopfield.gdns")

export(String, FILE, "*.lfld") var asset = ""
export(int, 1, 100000) var count = 2000
export(bool) var auto_emitter = true                     # at the bottom centre of the field's box
export(Vector3) var emitter = Vector3(0.5, 0.5, 0.05)  # field coordinates (world units of the bake)
export(float) var emitter_radius = 0.1
export(float) var lifetime = 2.0                        # seconds: the trail an artist sees
export(float) var particle_size = 0.012
export(float) var speed_scale = 1.0                     # the colour's top speed, as a share of the field's
export(Color) var slow_colour = Color(0.9, 0.25, 0.05)
export(Color) var fast_colour = Color(1.0, 0.95, 0.6)
export(int) var seed_value = 1
export(bool) var playing = true                          # advance with the frame's delta

var field = null
var time_frames = 0.0
var positions = PoolVector3Array()
var ages = PoolRealArray()
var rng = RandomNumberGenerator.new()
var top_speed = 1.0

func _ready():
	field = LoopField.new()
	if field.open(asset) != 0:
		push_error("LoopFieldParticles: " + field.get_error())
		field = null
		return
	top_speed = max(field.info()["max_speed"] * speed_scale, 1e-6)
	if auto_emitter:
		var box = field.bounds()
		emitter = box.position + box.size * Vector3(0.5, 0.5, 0.06)
		emitter_radius = 0.08 * min(box.size.x, box.size.y)
	rng.seed = seed_value
	var mesh = SphereMesh.new()
	mesh.radius = particle_size
	mesh.height = 2.0 * particle_size
	mesh.radial_segments = 6
	mesh.rings = 3
	var material = SpatialMaterial.new()
	material.flags_unshaded = true
	material.vertex_color_use_as_albedo = true
	mesh.material = material
	multimesh = MultiMesh.new()
	multimesh.transform_format = MultiMesh.TRANSFORM_3D
	multimesh.color_format = MultiMesh.COLOR_FLOAT
	multimesh.mesh = mesh
	multimesh.instance_count = count
	positions.resize(count)
	ages.resize(count)
	for i in range(count):
		positions[i] = spawn()
		ages[i] = rng.randf() * lifetime  # staggered, so the stream is steady from the start
	show_particles(field.sample_batch(time_frames, positions))

func spawn():
	var d = Vector3(rng.randf() - 0.5, rng.randf() - 0.5, rng.randf() - 0.5) * 2.0
	return emitter + d.normalized() * emitter_radius * pow(rng.randf(), 1.0 / 3.0)

# Advances every particle by `seconds` through the loop (its time in frames moves by seconds * fps).
func step(seconds):
	if field == null:
		return
	var fps = field.fps()
	var half = field.sample_batch(time_frames, positions)
	var middle = PoolVector3Array()
	middle.resize(count)
	for i in range(count):
		middle[i] = positions[i] + 0.5 * seconds * half[i]
	var v = field.sample_batch(time_frames + 0.5 * seconds * fps, middle)
	var box = field.bounds()
	for i in range(count):
		var p = positions[i] + seconds * v[i]
		ages[i] += seconds
		if ages[i] > lifetime or not box.has_point(p):
			p = spawn()
			ages[i] = 0.0
		positions[i] = p
	time_frames += seconds * fps
	show_particles(v)

func show_particles(velocities):
	for i in range(count):
		multimesh.set_instance_transform(i, Transform(Basis(), positions[i]))
		var s = clamp(velocities[i].length() / top_speed, 0.0, 1.0) if velocities.size() == count else 0.0
		var c = slow_colour.linear_interpolate(fast_colour, s)
		c.a = 1.0 - ages[i] / lifetime
		multimesh.set_instance_color(i, c)

func _process(delta):
	if playing:
		step(delta)
