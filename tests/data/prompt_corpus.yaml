# Prompt-regression corpus for the planner (tests/test_planning_corpus.py).
# Scenes are hand-written descriptions: "tabletop" is synthetic, the others describe real
# photos bundled with scikit-image (coffee, astronaut, rocket, chelsea, stereo_motorcycle)
# and scikit-learn (china.jpg). Boxes are [x0, y0, x1, y1] px; depth in metres.
# Entry fields: scene, text, task (insert|remove|control|unsupported), targets ("$new" = the
# inserted object's id), direction ([x,y,z] | toward:ID | away_from:ID | spin:cw | spin:ccw),
# props ({object: {field: [lo, hi]}}; speed = |velocity| of the first action or the insert, m/s).
scenes:
  tabletop:
    size: [640, 480]
    view: side
    focal_px: 700
    horizon_row: 150
    supports: [{id: table, kind: table, from: [40, 360], to: [600, 360]}]
    objects:
      - {id: ball_0, label: red rubber ball, box: [100, 300, 160, 360], depth: 2.0, layer: 0, material: rubber, color: red, shape: round}
      - {id: book_0, label: blue book, box: [250, 320, 380, 360], depth: 2.0, layer: 0, material: paper, color: blue, shape: flat}
      - {id: block_0, label: green toy block, box: [285, 290, 325, 320], depth: 2.0, layer: 0, material: wood, color: green, shape: box}
      - {id: cup_0, label: white ceramic cup, box: [420, 300, 470, 360], depth: 2.1, layer: 1, material: ceramic, color: white, shape: tall}
      - {id: cup_1, label: white ceramic cup, box: [520, 300, 570, 360], depth: 2.4, layer: 1, material: ceramic, color: white, shape: tall}
  coffee:  # skimage.data.coffee(): cup of coffee with a spoon on a saucer, seen from above
    size: [600, 400]
    view: top
    focal_px: 650
    horizon_row: -1500
    supports: []
    objects:
      - {id: cup_0, label: white ceramic coffee cup, box: [175, 35, 445, 300], depth: 0.55, layer: 0, material: ceramic, color: white, shape: round}
      - {id: saucer_0, label: white ceramic saucer, box: [95, 15, 535, 390], depth: 0.6, layer: 1, material: ceramic, color: white, shape: round}
      - {id: spoon_0, label: silver metal spoon, box: [60, 250, 300, 335], depth: 0.57, layer: 0, material: metal, color: silver, shape: long}
  astronaut:  # skimage.data.astronaut(): astronaut portrait, flag upper left, shuttle model upper right
    size: [512, 512]
    view: side
    focal_px: 600
    horizon_row: 250
    supports: [{id: floor, kind: ground, from: [0, 511], to: [511, 511]}]
    objects:
      - {id: astronaut_0, label: astronaut in a white spacesuit, box: [120, 40, 470, 512], depth: 1.5, layer: 0, material: fabric, color: white, shape: tall}
      - {id: flag_0, label: american flag, box: [0, 0, 150, 230], depth: 3.0, layer: 1, material: fabric, shape: flat}
      - {id: shuttle_0, label: space shuttle model, box: [345, 20, 500, 160], depth: 2.5, layer: 1, material: plastic, color: white}
  rocket:  # skimage.data.rocket(): rocket on the launch pad beside its tower
    size: [640, 427]
    view: side
    focal_px: 800
    horizon_row: 330
    supports: [{id: pad, kind: ground, from: [0, 405], to: [640, 405]}]
    objects:
      - {id: rocket_0, label: white rocket, box: [255, 40, 345, 400], depth: 40, layer: 0, material: metal, color: white, shape: tall}
      - {id: tower_0, label: launch tower, box: [350, 20, 470, 405], depth: 45, layer: 1, movable: false, material: metal}
  motorcycle:  # skimage.data.stereo_motorcycle(): motorcycle in a room, GT disparity ~ 0.9 m away
    size: [741, 500]
    view: side
    focal_px: 995
    horizon_row: -10
    supports: [{id: floor, kind: ground, from: [0, 480], to: [741, 480]}]
    objects:
      - {id: motorcycle_0, label: black motorcycle, box: [90, 100, 700, 480], depth: 0.9, layer: 0, material: metal, color: black}
      - {id: helmet_0, label: motorcycle helmet, box: [395, 20, 475, 100], depth: 0.85, layer: 0, material: plastic, color: silver, shape: round}
      - {id: toolbox_0, label: red toolbox, box: [10, 390, 120, 480], depth: 1.2, layer: 1, material: metal, color: red, shape: box}
  china:  # sklearn load_sample_image('china.jpg'): temple roof among trees
    size: [640, 427]
    view: side
    focal_px: 700
    horizon_row: 300
    supports: [{id: ground, kind: ground, from: [0, 420], to: [640, 420]}]
    objects:
      - {id: temple_0, label: chinese temple, box: [0, 80, 420, 427], depth: 30, layer: 0, movable: false, material: wood}
      - {id: tree_0, label: green tree, box: [420, 0, 640, 427], depth: 25, layer: 0, movable: false, color: green}
  chelsea:  # skimage.data.chelsea(): a tabby cat
    size: [451, 300]
    view: side
    focal_px: 500
    horizon_row: 150
    supports: [{id: floor, kind: ground, from: [0, 299], to: [451, 299]}]
    objects:
      - {id: cat_0, label: orange tabby cat, box: [40, 20, 400, 300], depth: 0.8, layer: 0, material: fabric, color: orange}
  coffee_auto:  # what automatic proposals on skimage coffee() look like: labels by colour and shape only
    size: [600, 400]
    view: top
    focal_px: 650
    horizon_row: -1500
    supports: []
    objects:
      - {id: brown_irregular_object, label: brown irregular object, box: [318, 186, 406, 325], depth: 0.6, layer: 0, color: brown, shape: irregular}
      - {id: orange_round_object, label: orange round object, box: [174, 18, 408, 208], depth: 0.6, layer: 0, color: orange, shape: round}
      - {id: orange_tall_object, label: orange tall object, box: [396, 67, 424, 124], depth: 0.6, layer: 0, color: orange, shape: tall}

entries:
  # tabletop (synthetic side view)
  - {scene: tabletop, text: push the red ball to the right, task: control, targets: [ball_0], direction: [1, 0, 0]}
  - {scene: tabletop, text: gently push the left cup to the left, task: control, targets: [cup_0], direction: [-1, 0, 0], props: {cup_0: {speed: [0.05, 1.5]}}}
  - {scene: tabletop, text: shove the cup on the right hard toward the camera, task: control, targets: [cup_1], direction: [0, 0, -1]}
  - {scene: tabletop, text: drop a rubber ball on the book, task: insert, targets: [$new, book_0], direction: [0, 1, 0], props: {$new: {elasticity: [0.7, 0.9]}}}
  - {scene: tabletop, text: remove the book, task: remove, targets: [book_0]}
  - {scene: tabletop, text: throw the ball at the right cup, task: control, targets: [ball_0], direction: toward:cup_1}
  - {scene: tabletop, text: spin the ball counterclockwise, task: control, targets: [ball_0], direction: spin:ccw}
  - {scene: tabletop, text: knock the green block off the book, task: control, targets: [block_0], direction: [-1, 0, 0]}
  - {scene: tabletop, text: pull the book toward the camera, task: control, targets: [book_0], direction: [0, 0, -1]}
  - {scene: tabletop, text: push the book and the ball to the left, task: control, targets: [book_0, ball_0], direction: [-1, 0, 0]}
  - {scene: tabletop, text: lift the left cup, task: control, targets: [cup_0], direction: [0, -1, 0]}
  - {scene: tabletop, text: add a heavy steel ball next to the right cup, task: insert, targets: [$new, cup_1], props: {$new: {mass_kg: [1.5, 10]}}}
  - {scene: tabletop, text: roll a marble toward the book, task: insert, targets: [$new, book_0], direction: toward:book_0}
  - {scene: tabletop, text: push the blue book away from the camera, task: control, targets: [book_0], direction: [0, 0, 1]}
  - {scene: tabletop, text: nudge the ball slightly to the right, task: control, targets: [ball_0], direction: [1, 0, 0], props: {ball_0: {speed: [0.01, 1.0]}}}
  - {scene: tabletop, text: "Please kick the ball really hard to the left!", task: control, targets: [ball_0], direction: [-1, 0, 0], props: {ball_0: {speed: [2.0, 50]}}}
  - {scene: tabletop, text: push both cups to the right, task: control, targets: [cup_0, cup_1], direction: [1, 0, 0]}
  - {scene: tabletop, text: slide the cup on the right to the left, task: control, targets: [cup_1], direction: [-1, 0, 0]}
  - {scene: tabletop, text: spin the nearest cup fast, task: control, targets: [cup_0], direction: spin:cw}
  - {scene: tabletop, text: toss the green block into the air, task: control, targets: [block_0], direction: [0, -1, 0]}
  - {scene: tabletop, text: make the red ball bounce, task: control, targets: [ball_0], direction: [0, -1, 0], props: {ball_0: {elasticity: [0.8, 0.9]}}}
  # coffee (real photo, top view)
  - {scene: coffee, text: push the cup to the left, task: control, targets: [cup_0], direction: [-1, 0, 0]}
  - {scene: coffee, text: slide the spoon up, task: control, targets: [spoon_0], direction: [0, -1, 0]}
  - {scene: coffee, text: spin the saucer clockwise, task: control, targets: [saucer_0], direction: spin:cw}
  - {scene: coffee, text: remove the spoon, task: remove, targets: [spoon_0]}
  - {scene: coffee, text: roll a small glass marble at the cup, task: insert, targets: [$new, cup_0], direction: toward:cup_0, props: {$new: {mass_kg: [0.1, 0.5]}}}
  - {scene: coffee, text: flick the spoon off the saucer, task: control, targets: [spoon_0], direction: away_from:saucer_0}
  - {scene: coffee, text: gently push the saucer to the right, task: control, targets: [saucer_0], direction: [1, 0, 0]}
  - {scene: coffee, text: lift the mug, task: control, targets: [cup_0], direction: [0, 0, -1]}
  # astronaut (real photo, side view)
  - {scene: astronaut, text: push the astronaut to the left, task: control, targets: [astronaut_0], direction: [-1, 0, 0]}
  - {scene: astronaut, text: throw a red ball at the astronaut, task: insert, targets: [$new, astronaut_0], direction: toward:astronaut_0}
  - {scene: astronaut, text: remove the flag, task: remove, targets: [flag_0]}
  - {scene: astronaut, text: make the shuttle model fly up, task: control, targets: [shuttle_0], direction: [0, -1, 0]}
  - {scene: astronaut, text: spin the astronaut slowly, task: control, targets: [astronaut_0], direction: spin:cw}
  # rocket (real photo, side view)
  - {scene: rocket, text: launch the rocket, task: control, targets: [rocket_0], direction: [0, -1, 0]}
  - {scene: rocket, text: push the rocket to the left, task: control, targets: [rocket_0], direction: [-1, 0, 0]}
  - {scene: rocket, text: remove the launch tower, task: remove, targets: [tower_0]}
  - {scene: rocket, text: drop a boulder on the rocket, task: insert, targets: [$new, rocket_0], direction: [0, 1, 0], props: {$new: {mass_kg: [2, 10]}}}
  - {scene: rocket, text: make the rocket fly away from the camera, task: control, targets: [rocket_0], direction: [0, 0, 1]}
  # motorcycle (real photo, side view)
  - {scene: motorcycle, text: push the motorcycle to the left, task: control, targets: [motorcycle_0], direction: [-1, 0, 0]}
  - {scene: motorcycle, text: knock the helmet off the motorcycle, task: control, targets: [helmet_0], direction: [1, 0, 0]}
  - {scene: motorcycle, text: remove the red toolbox, task: remove, targets: [toolbox_0]}
  - {scene: motorcycle, text: drop a wooden block on the helmet, task: insert, targets: [$new, helmet_0], direction: [0, 1, 0], props: {$new: {friction: [0.3, 0.7]}}}
  - {scene: motorcycle, text: pull the bike toward the camera, task: control, targets: [motorcycle_0], direction: [0, 0, -1]}
  - {scene: motorcycle, text: kick the toolbox to the right hard, task: control, targets: [toolbox_0], direction: [1, 0, 0]}
  # china (real photo, side view)
  - {scene: china, text: drop a ball on the temple, task: insert, targets: [$new, temple_0], direction: [0, 1, 0]}
  - {scene: china, text: remove the tree, task: remove, targets: [tree_0]}
  - {scene: china, text: throw a rock at the temple, task: insert, targets: [$new, temple_0], direction: toward:temple_0}
  - {scene: china, text: add a big red box to the left of the tree, task: insert, targets: [$new, tree_0]}
  # chelsea (real photo, side view)
  - {scene: chelsea, text: push the cat to the right, task: control, targets: [cat_0], direction: [1, 0, 0]}
  - {scene: chelsea, text: drop a bouncy yellow ball on the cat, task: insert, targets: [$new, cat_0], direction: [0, 1, 0], props: {$new: {elasticity: [0.8, 0.9]}}}
  # a second round of paraphrases (four of them needed lexicon additions: take off, tip over,
  # toward the top right, blast)
  - {scene: tabletop, text: give the ball a gentle nudge to the left, task: control, targets: [ball_0], direction: [-1, 0, 0]}
  - {scene: tabletop, text: send the left cup flying to the right, task: control, targets: [cup_0], direction: [1, 0, 0]}
  - {scene: tabletop, text: "could you drag the book to the right a little?", task: control, targets: [book_0], direction: [1, 0, 0]}
  - {scene: tabletop, text: hit the ball hard toward the book, task: control, targets: [ball_0], direction: toward:book_0}
  - {scene: tabletop, text: remove both cups, task: remove, targets: [cup_0, cup_1]}
  - {scene: tabletop, text: delete the ball and the block, task: remove, targets: [ball_0, block_0]}
  - {scene: tabletop, text: pick up the left cup, task: control, targets: [cup_0], direction: [0, -1, 0]}
  - {scene: coffee, text: rotate the spoon anticlockwise, task: control, targets: [spoon_0], direction: spin:ccw}
  - {scene: coffee, text: move the saucer away from the camera, task: control, targets: [saucer_0], direction: [0, 0, 1]}
  - {scene: coffee, text: push the spoon towards the top right, task: control, targets: [spoon_0], direction: [1, -1, 0]}
  - {scene: rocket, text: make the rocket take off, task: control, targets: [rocket_0], direction: [0, -1, 0]}
  - {scene: rocket, text: blast the rocket off into the sky, task: control, targets: [rocket_0], direction: [0, -1, 0]}
  - {scene: astronaut, text: "drop a beach ball onto the astronaut's head", task: insert, targets: [$new, astronaut_0], direction: [0, 1, 0]}
  - {scene: astronaut, text: get rid of the flag, task: remove, targets: [flag_0]}
  - {scene: china, text: throw a stone at the tree, task: insert, targets: [$new, tree_0], direction: toward:tree_0}
  - {scene: china, text: place a wooden crate beside the temple, task: insert, targets: [$new, temple_0], props: {$new: {friction: [0.3, 0.7]}}}
  - {scene: motorcycle, text: tip over the motorcycle, task: control, targets: [motorcycle_0]}
  - {scene: chelsea, text: make the cat jump, task: control, targets: [cat_0], direction: [0, -1, 0]}
  # automatic labels (no nouns but 'object'): colour, shape and position do the picking
  - {scene: coffee_auto, text: push the orange round object to the left, task: control, targets: [orange_round_object], direction: [-1, 0, 0]}
  - {scene: coffee_auto, text: remove the brown object, task: remove, targets: [brown_irregular_object]}
  - {scene: coffee_auto, text: roll a marble at the tall object, task: insert, targets: [$new, orange_tall_object], direction: toward:orange_tall_object}
  - {scene: coffee_auto, text: push the brown one up, task: control, targets: [brown_irregular_object], direction: [0, -1, 0]}
  - {scene: coffee_auto, text: spin the round object counterclockwise, task: control, targets: [orange_round_object], direction: spin:ccw}
  - {scene: coffee_auto, text: slide the rightmost object to the right, task: control, targets: [orange_tall_object], direction: [1, 0, 0]}
  # out of scope or unclear: a reason, never a guess or a crash
  - {scene: coffee, text: make the cup melt, task: unsupported}
  - {scene: coffee, text: paint the saucer blue, task: unsupported}
  - {scene: coffee, text: pour more coffee into the cup, task: unsupported}
  - {scene: coffee, text: drop the spoon, task: unsupported}
  - {scene: astronaut, text: "what is in this picture?", task: unsupported}
  - {scene: astronaut, text: make the astronaut dance, task: unsupported}
  - {scene: tabletop, text: push the elephant to the left, task: unsupported}
  - {scene: tabletop, text: push the cup, task: unsupported}
  - {scene: tabletop, text: "", task: unsupported}
  - {scene: tabletop, text: asdf qwerty zxcv, task: unsupported}
  - {scene: motorcycle, text: shake the motorcycle, task: unsupported}
  - {scene: rocket, text: push the tower, task: unsupported}
  - {scene: china, text: push the temple to the left, task: unsupported}
  - {scene: coffee_auto, text: spin the orange object, task: unsupported}
  - {scene: coffee_auto, text: push the cup to the left, task: unsupported}
