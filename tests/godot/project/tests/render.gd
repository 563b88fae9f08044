# godot.render: the windowed engine renders the addon's comparison scene (samples/godot/demo: its
# particles over the default loop on the left, the simple loop on the right) at loop frames K - 1,
# K, K + 1 and 2K, and saves each picture. Checks that particles are visible (pixels well above the background)
# and that they move between the pictures. Run under xvfb-run; the exit code starts at 1 and only a
# full pass sets it to 0 and prints PASS (a script error leaves it at 1).
extends SceneTree

var stage = 0
var wait = 0
var targets = []
var shots = []
var systems = []
var out_dir = ""
var failures = 0

func _init():
	OS.exit_code = 1

func check(ok, what):
	if not ok:
		failures += 1
		printerr("FAIL: ", what)

func build():
	out_dir = OS.get_environment("LOOPFIELD_GODOT_OUT")
	var scene = load("res://demo/comparison.tscn").instance()
	for pivot in ["Default", "Simple"]:
		var p = scene.get_node(pivot + "/Particles")
		p.playing = false  # stepped to the frames asked for, below
		p.count = 1500
		systems.append(p)
	root.add_child(scene)  # _ready opens the fields and frames the camera
	for p in systems:
		check(p.field != null, "the particles opened " + p.asset)
	var K = systems[0].field.frame_count()
	targets = [K - 1, K, K + 1, 2 * K]

# Steps every system to loop frame `frame`, one frame (1 / fps seconds) at a time.
func advance_to(frame):
	for p in systems:
		while p.time_frames < frame - 1e-6:
			p.step(1.0 / p.field.fps())

func bright_pixels(image):
	image.lock()
	var n = 0
	for y in range(0, image.get_height(), 2):
		for x in range(0, image.get_width(), 2):
			var c = image.get_pixel(x, y)
			if c.r + c.g + c.b > 0.6:
				n += 1
	image.unlock()
	return n

func _idle(_delta):
	if stage == 0:
		build()
		stage = 1
		return false
	if wait > 0:
		wait -= 1
		return false
	if stage == 1:  # the next target: move there, let two frames draw it
		if shots.size() == targets.size():
			finish()
			return false
		advance_to(targets[shots.size()])
		wait = 2
		stage = 2
		return false
	# stage 2: capture what was drawn
	var image = root.get_texture().get_data()
	var name = "godot-frame-%d.png" % targets[shots.size()]
	image.save_png(out_dir + "/" + name)
	shots.append(image)
	var bright = bright_pixels(image)
	print(name, ": ", bright, " bright pixels of ", image.get_width() * image.get_height() / 4)
	check(bright > 200, "particles visible at frame " + str(targets[shots.size() - 1]))
	stage = 1
	return false

func finish():
	for i in range(1, shots.size()):
		var a = shots[i - 1]
		var b = shots[i]
		a.lock()
		b.lock()
		var changed = 0
		for y in range(0, a.get_height(), 2):
			for x in range(0, a.get_width(), 2):
				if a.get_pixel(x, y) != b.get_pixel(x, y):
					changed += 1
		a.unlock()
		b.unlock()
		check(changed > 100, "particles move between frames " + str(targets[i - 1]) + " and " + str(targets[i]) + " (" + str(changed) + " pixels changed)")
	if failures == 0:
		OS.exit_code = 0
		print("PASS godot.render")
	quit()
