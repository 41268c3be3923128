# The planner's instruction corpus in the shared corpus schema (version 1), read by
# tests/test_planning_corpus.py, tools/bench_planning.py and `physlayer eval`.
# Scenes are hand-written descriptions: "tabletop" is synthetic, the others describe real
# photos -- bundled with scikit-image (coffee, astronaut, rocket, chelsea, stereo_motorcycle)
# and scikit-learn (china.jpg), and PhysGen-style tabletop photos (pool balls with numbers, a
# domino row, cutlery, books on a shelf, mugs, a piggy bank, a cairn of stones, a toy car).
# Boxes are [x0, y0, x1, y1] px; depth in metres.
# Case fields: id, scene, split (dev: tuned on | test: written before the resolver changed and
# never used to tune it), kind (plan), text, task (insert|remove|control|unsupported),
# targets ("$new" = the inserted object's id), direction ([x,y,z] | toward:ID | away_from:ID |
# spin:cw | spin:ccw), props ({object: {field: [lo, hi]}}; speed = |velocity| of the first
# action or the insert, m/s), outcome ({object: {moved: left|right|up|down|any, min_px: N,
# may_leave: bool} | still}: what a control run must show when simulated).
version: 1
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
  pool:  # a pool table from above (PhysGen's pool photo): the cue ball and a racked triangle
    size: [640, 400]
    view: top
    focal_px: 700
    horizon_row: -1500
    supports: []
    objects:
      - {id: cue, label: white cue ball, box: [147, 187, 173, 213], depth: 1.5, material: plastic, color: white, shape: round}
      - {id: ball_1, label: yellow 1 ball, box: [407, 187, 433, 213], depth: 1.5, material: plastic, color: yellow, shape: round}
      - {id: ball_2, label: blue 2 ball, box: [430, 200, 456, 226], depth: 1.5, material: plastic, color: blue, shape: round}
      - {id: ball_3, label: red 3 ball, box: [453, 214, 479, 240], depth: 1.5, material: plastic, color: red, shape: round}
      - {id: ball_4, label: purple 4 ball, box: [476, 227, 502, 253], depth: 1.5, material: plastic, color: purple, shape: round}
      - {id: ball_5, label: orange 5 ball, box: [499, 134, 525, 160], depth: 1.5, material: plastic, color: orange, shape: round}
      - {id: ball_6, label: green 6 ball, box: [499, 214, 525, 240], depth: 1.5, material: plastic, color: green, shape: round}
      - {id: ball_7, label: maroon 7 ball, box: [476, 174, 502, 200], depth: 1.5, material: plastic, color: maroon, shape: round}
      - {id: ball_8, label: black 8 ball, box: [453, 187, 479, 213], depth: 1.5, material: plastic, color: black, shape: round}
      - {id: ball_9, label: yellow striped 9 ball, box: [430, 174, 456, 200], depth: 1.5, material: plastic, color: yellow, shape: round}
      - {id: ball_10, label: blue striped 10 ball, box: [453, 160, 479, 186], depth: 1.5, material: plastic, color: blue, shape: round}
      - {id: ball_11, label: red striped 11 ball, box: [476, 147, 502, 173], depth: 1.5, material: plastic, color: red, shape: round}
      - {id: ball_12, label: purple striped 12 ball, box: [499, 240, 525, 266], depth: 1.5, material: plastic, color: purple, shape: round}
      - {id: ball_13, label: orange striped 13 ball, box: [499, 160, 525, 186], depth: 1.5, material: plastic, color: orange, shape: round}
      - {id: ball_14, label: green striped 14 ball, box: [476, 200, 502, 226], depth: 1.5, material: plastic, color: green, shape: round}
      - {id: ball_15, label: maroon striped 15 ball, box: [499, 187, 525, 213], depth: 1.5, material: plastic, color: maroon, shape: round}
  ball_shelf:  # pool balls lined up on a wall shelf that ends before the picture does
    size: [640, 420]
    view: side
    focal_px: 800
    horizon_row: 200
    supports:
      - {id: shelf, kind: shelf, from: [80, 260], to: [520, 260]}
      - {id: floor, kind: ground, from: [0, 410], to: [640, 410]}
    objects:
      - {id: ball_3, label: red 3 ball, box: [150, 224, 186, 260], depth: 1.2, material: plastic, color: red, shape: round}
      - {id: ball_8, label: black 8 ball, box: [230, 224, 266, 260], depth: 1.2, material: plastic, color: black, shape: round}
      - {id: cue, label: white cue ball, box: [310, 224, 346, 260], depth: 1.2, material: plastic, color: white, shape: round}
      - {id: ball_5, label: orange 5 ball, box: [400, 224, 436, 260], depth: 1.2, material: plastic, color: orange, shape: round}
  dominoes:  # a row of dominoes standing on a table (PhysGen's domino photo), seen from the side
    size: [640, 360]
    view: side
    focal_px: 700
    horizon_row: 150
    supports: [{id: table, kind: table, from: [0, 300], to: [640, 300]}]
    objects:
      - {id: ball_0, label: small rubber ball, box: [70, 280, 90, 300], depth: 0.6, material: rubber, color: red, shape: round}
      - {id: domino_1, label: domino 1, box: [200, 242, 212, 300], depth: 0.6, material: wood, color: white, shape: tall}
      - {id: domino_2, label: domino 2, box: [240, 242, 252, 300], depth: 0.6, material: wood, color: white, shape: tall}
      - {id: domino_3, label: domino 3, box: [280, 242, 292, 300], depth: 0.6, material: wood, color: white, shape: tall}
      - {id: domino_4, label: domino 4, box: [320, 242, 332, 300], depth: 0.6, material: wood, color: white, shape: tall}
      - {id: domino_5, label: domino 5, box: [360, 242, 372, 300], depth: 0.6, material: wood, color: white, shape: tall}
      - {id: domino_6, label: domino 6, box: [400, 242, 412, 300], depth: 0.6, material: wood, color: white, shape: tall}
  utensils:  # cutlery beside a plate, from above
    size: [600, 400]
    view: top
    focal_px: 650
    horizon_row: -1500
    supports: []
    objects:
      - {id: plate_0, label: white ceramic plate, box: [180, 80, 420, 320], depth: 0.62, layer: 1, material: ceramic, color: white, shape: round}
      - {id: spoon_0, label: silver spoon, box: [20, 40, 170, 80], depth: 0.6, material: metal, color: silver, shape: long}
      - {id: spoon_1, label: silver spoon, box: [440, 60, 540, 85], depth: 0.6, material: metal, color: silver, shape: long}
      - {id: fork_0, label: silver fork, box: [440, 150, 580, 180], depth: 0.6, material: metal, color: silver, shape: long}
      - {id: knife_0, label: table knife, box: [440, 250, 590, 275], depth: 0.6, material: metal, color: silver, shape: long}
      - {id: napkin_0, label: blue napkin, box: [20, 250, 160, 370], depth: 0.6, material: fabric, color: blue, shape: flat}
  books:  # books standing on a shelf, one lying flat with a candle on it
    size: [640, 480]
    view: side
    focal_px: 700
    horizon_row: 200
    supports:
      - {id: shelf, kind: shelf, from: [40, 380], to: [600, 380]}
      - {id: floor, kind: ground, from: [0, 470], to: [640, 470]}
    objects:
      - {id: book_0, label: red book, box: [100, 250, 140, 380], depth: 1.5, material: paper, color: red, shape: tall}
      - {id: book_1, label: blue book, box: [140, 240, 175, 380], depth: 1.5, material: paper, color: blue, shape: tall}
      - {id: book_2, label: green book, box: [175, 260, 210, 380], depth: 1.5, material: paper, color: green, shape: tall}
      - {id: book_3, label: tall brown book, box: [210, 220, 250, 380], depth: 1.5, material: paper, color: brown, shape: tall}
      - {id: book_4, label: yellow book, box: [330, 350, 470, 380], depth: 1.5, material: paper, color: yellow, shape: flat}
      - {id: candle_0, label: white candle, box: [380, 290, 410, 350], depth: 1.5, color: white, shape: tall}
  mugs:  # a mug, a cup on its saucer and a drinking glass on a table
    size: [640, 420]
    view: side
    focal_px: 650
    horizon_row: 180
    supports: [{id: table, kind: table, from: [20, 340], to: [620, 340]}]
    objects:
      - {id: mug_0, label: blue mug, box: [80, 270, 150, 340], depth: 1.0, material: ceramic, color: blue, shape: tall}
      - {id: saucer_0, label: white saucer, box: [250, 328, 380, 340], depth: 1.0, material: ceramic, color: white, shape: flat}
      - {id: cup_0, label: white cup, box: [280, 270, 350, 328], depth: 1.0, material: ceramic, color: white, shape: tall}
      - {id: glass_0, label: drinking glass, box: [460, 250, 510, 340], depth: 1.0, material: glass, shape: tall}
  pig_ball:  # PhysGen's pig_ball photo: a piggy bank on a book on a shelf, a ball at the shelf's end
    size: [512, 512]
    view: side
    focal_px: 550
    horizon_row: 250
    supports:
      - {id: shelf, kind: shelf, from: [0, 300], to: [330, 300]}
      - {id: floor, kind: ground, from: [0, 500], to: [512, 500]}
    objects:
      - {id: book_0, label: book, box: [60, 270, 250, 300], depth: 1.2, material: paper, color: brown, shape: flat}
      - {id: pig_0, label: pink piggy bank, box: [100, 190, 210, 270], depth: 1.2, material: ceramic, color: pink}
      - {id: ball_0, label: ball, box: [270, 255, 315, 300], depth: 1.2, material: rubber, color: grey, shape: round}
  stones:  # a cairn of stones on a wooden table, a wooden cube and a glass vase beside it
    size: [512, 384]
    view: side
    focal_px: 600
    horizon_row: 150
    supports: [{id: table, kind: table, from: [0, 360], to: [512, 360]}]
    objects:
      - {id: vase_0, label: vase, box: [60, 260, 110, 360], depth: 1.0, material: glass, shape: tall}
      - {id: stone_0, label: grey rock, box: [180, 300, 330, 360], depth: 1.0, material: stone, color: grey}
      - {id: stone_1, label: yellow stone, box: [200, 250, 310, 300], depth: 1.0, material: stone, color: yellow}
      - {id: stone_2, label: yellow stone, box: [225, 210, 285, 250], depth: 1.0, material: stone, color: yellow}
      - {id: cube_0, label: wooden cube, box: [380, 310, 430, 360], depth: 1.0, material: wood, shape: box}
  toy_car:  # a toy car on the floor beside a cardboard box
    size: [640, 400]
    view: side
    focal_px: 600
    horizon_row: 120
    supports: [{id: floor, kind: ground, from: [0, 380], to: [640, 380]}]
    objects:
      - {id: car_0, label: red toy car, box: [250, 320, 390, 380], depth: 1.5, material: plastic, color: red}
      - {id: box_0, label: cardboard box, box: [470, 290, 580, 380], depth: 1.5, material: cardboard, color: brown, shape: box}

cases:
  # ---- TEST part: written before the resolver changed; never used to tune it ----
  # pool (top view)
  - {id: t-pool-01, scene: pool, split: test, kind: plan, text: hit the cue ball, task: control, targets: [cue], direction: [1, 0, 0], outcome: {cue: {moved: right, min_px: 40}}}
  - {id: t-pool-02, scene: pool, split: test, kind: plan, text: remove the 8 ball, task: remove, targets: [ball_8]}
  - {id: t-pool-03, scene: pool, split: test, kind: plan, text: hit the cue ball into the 1 ball, task: control, targets: [cue], direction: toward:ball_1, outcome: {cue: {moved: right, min_px: 100}}}
  - {id: t-pool-04, scene: pool, split: test, kind: plan, text: take away the black ball, task: remove, targets: [ball_8]}
  - {id: t-pool-05, scene: pool, split: test, kind: plan, text: get rid of all the striped balls, task: remove, targets: [ball_9, ball_10, ball_11, ball_12, ball_13, ball_14, ball_15]}
  - {id: t-pool-06, scene: pool, split: test, kind: plan, text: strike the white ball gently to the left, task: control, targets: [cue], direction: [-1, 0, 0], outcome: {cue: {moved: left, min_px: 15}}}
  - {id: t-pool-07, scene: pool, split: test, kind: plan, text: push the 5 ball up, task: control, targets: [ball_5], direction: [0, -1, 0], outcome: {ball_5: {moved: up, min_px: 20}}}
  - {id: t-pool-08, scene: pool, split: test, kind: plan, text: "spin the cue ball clockwise", task: control, targets: [cue], direction: spin:cw}
  - {id: t-pool-09, scene: pool, split: test, kind: plan, text: could you remove the cue ball please, task: remove, targets: [cue]}
  - {id: t-pool-10, scene: pool, split: test, kind: plan, text: roll a marble toward the cue ball, task: insert, targets: [$new, cue], direction: toward:cue}
  - {id: t-pool-11, scene: pool, split: test, kind: plan, text: nudge the red 3 ball down a bit, task: control, targets: [ball_3], direction: [0, 1, 0], outcome: {ball_3: {moved: down, min_px: 8}}}
  - {id: t-pool-12, scene: pool, split: test, kind: plan, text: remove ball 12, task: remove, targets: [ball_12]}
  - {id: t-pool-13, scene: pool, split: test, kind: plan, text: shoot the cue ball at the eight ball, task: control, targets: [cue], direction: toward:ball_8}
  - {id: t-pool-14, scene: pool, split: test, kind: plan, text: paint the 8 ball blue, task: unsupported}
  # ball shelf (side view)
  - {id: t-bshelf-01, scene: ball_shelf, split: test, kind: plan, text: push the 3 ball off the shelf, task: control, targets: [ball_3], direction: [-1, 0, 0], outcome: {ball_3: {moved: left, min_px: 60, may_leave: true}}}
  - {id: t-bshelf-02, scene: ball_shelf, split: test, kind: plan, text: remove the cue ball, task: remove, targets: [cue]}
  - {id: t-bshelf-03, scene: ball_shelf, split: test, kind: plan, text: knock the 5 ball off the shelf, task: control, targets: [ball_5], direction: [1, 0, 0], outcome: {ball_5: {moved: right, min_px: 60, may_leave: true}}}
  - {id: t-bshelf-04, scene: ball_shelf, split: test, kind: plan, text: gently roll the black ball to the right, task: control, targets: [ball_8], direction: [1, 0, 0], outcome: {ball_8: {moved: right, min_px: 10}}}
  - {id: t-bshelf-05, scene: ball_shelf, split: test, kind: plan, text: drop a tennis ball on the 8 ball, task: insert, targets: [$new, ball_8], direction: [0, 1, 0], props: {$new: {mass_kg: [0.1, 0.2]}}}
  - {id: t-bshelf-06, scene: ball_shelf, split: test, kind: plan, text: remove the leftmost two balls, task: remove, targets: [ball_3, ball_8]}
  - {id: t-bshelf-07, scene: ball_shelf, split: test, kind: plan, text: hit the cue ball into the 5 ball, task: control, targets: [cue], direction: toward:ball_5}
  - {id: t-bshelf-08, scene: ball_shelf, split: test, kind: plan, text: remove the last ball, task: remove, targets: [ball_5]}
  - {id: t-bshelf-09, scene: ball_shelf, split: test, kind: plan, text: take the second ball from the left away, task: remove, targets: [ball_8]}
  # dominoes (side view)
  - {id: t-dom-01, scene: dominoes, split: test, kind: plan, text: knock over the first domino, task: control, targets: [domino_1]}
  - {id: t-dom-02, scene: dominoes, split: test, kind: plan, text: remove the third domino, task: remove, targets: [domino_3]}
  - {id: t-dom-03, scene: dominoes, split: test, kind: plan, text: remove domino 3, task: remove, targets: [domino_3]}
  - {id: t-dom-04, scene: dominoes, split: test, kind: plan, text: tip over the last domino, task: control, targets: [domino_6]}
  - {id: t-dom-05, scene: dominoes, split: test, kind: plan, text: remove the second domino from the left, task: remove, targets: [domino_2]}
  - {id: t-dom-06, scene: dominoes, split: test, kind: plan, text: push the first domino to the right, task: control, targets: [domino_1], direction: [1, 0, 0]}
  - {id: t-dom-07, scene: dominoes, split: test, kind: plan, text: roll the ball into the first domino, task: control, targets: [ball_0], direction: toward:domino_1, outcome: {ball_0: {moved: right, min_px: 60}}}
  - {id: t-dom-08, scene: dominoes, split: test, kind: plan, text: remove all the dominoes, task: remove, targets: [domino_1, domino_2, domino_3, domino_4, domino_5, domino_6]}
  - {id: t-dom-09, scene: dominoes, split: test, kind: plan, text: take out the middle domino, task: remove, targets: [domino_3]}
  - {id: t-dom-10, scene: dominoes, split: test, kind: plan, text: drop a marble on domino 6, task: insert, targets: [$new, domino_6], direction: [0, 1, 0]}
  - {id: t-dom-11, scene: dominoes, split: test, kind: plan, text: flick the red ball to the left, task: control, targets: [ball_0], direction: [-1, 0, 0]}
  - {id: t-dom-12, scene: dominoes, split: test, kind: plan, text: make the dominoes dance, task: unsupported}
  # utensils (top view)
  - {id: t-ute-01, scene: utensils, split: test, kind: plan, text: remove the big spoon, task: remove, targets: [spoon_0]}
  - {id: t-ute-02, scene: utensils, split: test, kind: plan, text: slide the small spoon to the left, task: control, targets: [spoon_1], direction: [-1, 0, 0], outcome: {spoon_1: {moved: left, min_px: 20}}}
  - {id: t-ute-03, scene: utensils, split: test, kind: plan, text: push the fork down, task: control, targets: [fork_0], direction: [0, 1, 0], outcome: {fork_0: {moved: down, min_px: 20}}}
  - {id: t-ute-04, scene: utensils, split: test, kind: plan, text: take the knife away, task: remove, targets: [knife_0]}
  - {id: t-ute-05, scene: utensils, split: test, kind: plan, text: remove the spoons, task: remove, targets: [spoon_0, spoon_1]}
  - {id: t-ute-06, scene: utensils, split: test, kind: plan, text: spin the plate anticlockwise, task: control, targets: [plate_0], direction: spin:ccw}
  - {id: t-ute-07, scene: utensils, split: test, kind: plan, text: slide the napkin to the right, task: control, targets: [napkin_0], direction: [1, 0, 0], outcome: {napkin_0: {moved: right, min_px: 20}}}
  - {id: t-ute-08, scene: utensils, split: test, kind: plan, text: place an apple on the plate, task: insert, targets: [$new, plate_0], props: {$new: {mass_kg: [0.1, 0.3]}}}
  - {id: t-ute-09, scene: utensils, split: test, kind: plan, text: nudge the largest spoon up, task: control, targets: [spoon_0], direction: [0, -1, 0]}
  - {id: t-ute-10, scene: utensils, split: test, kind: plan, text: remove the top right spoon, task: remove, targets: [spoon_1]}
  - {id: t-ute-11, scene: utensils, split: test, kind: plan, text: move the smallest spoon down, task: control, targets: [spoon_1], direction: [0, 1, 0]}
  - {id: t-ute-12, scene: utensils, split: test, kind: plan, text: bend the fork, task: unsupported}
  # books (side view, shelf)
  - {id: t-books-01, scene: books, split: test, kind: plan, text: remove the books, task: remove, targets: [book_0, book_1, book_2, book_3, book_4]}
  - {id: t-books-02, scene: books, split: test, kind: plan, text: remove the tallest book, task: remove, targets: [book_3]}
  - {id: t-books-03, scene: books, split: test, kind: plan, text: remove the yellow book, task: remove, targets: [book_4]}
  - {id: t-books-04, scene: books, split: test, kind: plan, text: push the red book to the left, task: control, targets: [book_0], direction: [-1, 0, 0], outcome: {book_0: {moved: left, min_px: 15}}}
  - {id: t-books-05, scene: books, split: test, kind: plan, text: knock the candle off the book, task: control, targets: [candle_0], direction: [1, 0, 0], outcome: {candle_0: {moved: right, min_px: 15, may_leave: true}}}
  - {id: t-books-06, scene: books, split: test, kind: plan, text: take away the first book, task: remove, targets: [book_0]}
  - {id: t-books-07, scene: books, split: test, kind: plan, text: drop an orange on the yellow book, task: insert, targets: [$new, book_4], direction: [0, 1, 0], props: {$new: {mass_kg: [0.1, 0.3]}}}
  - {id: t-books-08, scene: books, split: test, kind: plan, text: slide the flat book to the right, task: control, targets: [book_4], direction: [1, 0, 0], outcome: {book_4: {moved: right, min_px: 15}}}
  - {id: t-books-09, scene: books, split: test, kind: plan, text: remove the candle, task: remove, targets: [candle_0]}
  - {id: t-books-10, scene: books, split: test, kind: plan, text: remove the two leftmost books, task: remove, targets: [book_0, book_1]}
  - {id: t-books-11, scene: books, split: test, kind: plan, text: remove the green one, task: remove, targets: [book_2]}
  - {id: t-books-12, scene: books, split: test, kind: plan, text: burn the candle, task: unsupported}
  - {id: t-books-13, scene: books, split: test, kind: plan, text: push the yellow book off the shelf, task: control, targets: [book_4], direction: [1, 0, 0], outcome: {book_4: {moved: right, min_px: 60, may_leave: true}}}
  # mugs (side view)
  - {id: t-mugs-01, scene: mugs, split: test, kind: plan, text: slide the cup to the right, task: control, targets: [cup_0], direction: [1, 0, 0], outcome: {cup_0: {moved: right, min_px: 15}}}
  - {id: t-mugs-02, scene: mugs, split: test, kind: plan, text: push the mug to the left, task: control, targets: [mug_0], direction: [-1, 0, 0], outcome: {mug_0: {moved: left, min_px: 15}}}
  - {id: t-mugs-03, scene: mugs, split: test, kind: plan, text: remove the glass, task: remove, targets: [glass_0]}
  - {id: t-mugs-04, scene: mugs, split: test, kind: plan, text: remove the saucer, task: remove, targets: [saucer_0]}
  - {id: t-mugs-05, scene: mugs, split: test, kind: plan, text: gently slide the blue cup to the right, task: control, targets: [mug_0], direction: [1, 0, 0], outcome: {mug_0: {moved: right, min_px: 8}}}
  - {id: t-mugs-06, scene: mugs, split: test, kind: plan, text: push the drinking glass hard to the left, task: control, targets: [glass_0], direction: [-1, 0, 0], outcome: {glass_0: {moved: left, min_px: 30}}}
  - {id: t-mugs-07, scene: mugs, split: test, kind: plan, text: drop a sugar cube into the cup, task: insert, targets: [$new, cup_0], direction: [0, 1, 0], props: {$new: {mass_kg: [0.1, 0.1]}}}
  - {id: t-mugs-08, scene: mugs, split: test, kind: plan, text: slightly push the white cup left, task: control, targets: [cup_0], direction: [-1, 0, 0], outcome: {cup_0: {moved: left, min_px: 5}}}
  - {id: t-mugs-09, scene: mugs, split: test, kind: plan, text: pour coffee into the mug, task: unsupported}
  - {id: t-mugs-10, scene: mugs, split: test, kind: plan, text: lift the mug, task: control, targets: [mug_0], direction: [0, -1, 0]}
  - {id: t-mugs-11, scene: mugs, split: test, kind: plan, text: put a lemon next to the glass, task: insert, targets: [$new, glass_0]}
  # pig_ball (side view)
  - {id: t-pig-01, scene: pig_ball, split: test, kind: plan, text: roll the pink ball, task: control, targets: [ball_0], outcome: {ball_0: {moved: any, min_px: 15, may_leave: true}}}
  - {id: t-pig-02, scene: pig_ball, split: test, kind: plan, text: remove the book, task: remove, targets: [book_0]}
  - {id: t-pig-03, scene: pig_ball, split: test, kind: plan, text: push the piggy bank to the right, task: control, targets: [pig_0], direction: [1, 0, 0], outcome: {pig_0: {moved: right, min_px: 15, may_leave: true}}}
  - {id: t-pig-04, scene: pig_ball, split: test, kind: plan, text: knock the pig off the book, task: control, targets: [pig_0]}
  - {id: t-pig-05, scene: pig_ball, split: test, kind: plan, text: push the ball off the shelf, task: control, targets: [ball_0], direction: [1, 0, 0], outcome: {ball_0: {moved: right, min_px: 30, may_leave: true}}}
  - {id: t-pig-06, scene: pig_ball, split: test, kind: plan, text: drop a basketball on the piggy bank, task: insert, targets: [$new, pig_0], direction: [0, 1, 0], props: {$new: {mass_kg: [0.5, 0.7]}}}
  - {id: t-pig-07, scene: pig_ball, split: test, kind: plan, text: take the piggy bank away, task: remove, targets: [pig_0]}
  - {id: t-pig-08, scene: pig_ball, split: test, kind: plan, text: throw a tennis ball at the pig, task: insert, targets: [$new, pig_0], direction: toward:pig_0}
  - {id: t-pig-09, scene: pig_ball, split: test, kind: plan, text: smash the piggy bank, task: unsupported}
  # stones (side view)
  - {id: t-stone-01, scene: stones, split: test, kind: plan, text: slide the top yellow stone, task: control, targets: [stone_2], outcome: {stone_2: {moved: any, min_px: 10, may_leave: true}}}
  - {id: t-stone-02, scene: stones, split: test, kind: plan, text: remove the bottom stone, task: remove, targets: [stone_0]}
  - {id: t-stone-03, scene: stones, split: test, kind: plan, text: push the block to the right, task: control, targets: [cube_0], direction: [1, 0, 0], outcome: {cube_0: {moved: right, min_px: 15}}}
  - {id: t-stone-04, scene: stones, split: test, kind: plan, text: remove the glass, task: remove, targets: [vase_0]}
  - {id: t-stone-05, scene: stones, split: test, kind: plan, text: push the top stone to the left, task: control, targets: [stone_2], direction: [-1, 0, 0]}
  - {id: t-stone-06, scene: stones, split: test, kind: plan, text: remove the biggest stone, task: remove, targets: [stone_0]}
  - {id: t-stone-07, scene: stones, split: test, kind: plan, text: drop a brick on the wooden cube, task: insert, targets: [$new, cube_0], direction: [0, 1, 0], props: {$new: {mass_kg: [1.5, 4]}}}
  - {id: t-stone-08, scene: stones, split: test, kind: plan, text: remove the middle yellow stone, task: remove, targets: [stone_1]}
  - {id: t-stone-09, scene: stones, split: test, kind: plan, text: push the vase slightly to the left, task: control, targets: [vase_0], direction: [-1, 0, 0], outcome: {vase_0: {moved: left, min_px: 5}}}
  - {id: t-stone-10, scene: stones, split: test, kind: plan, text: remove the rock, task: remove, targets: [stone_0]}
  - {id: t-stone-11, scene: stones, split: test, kind: plan, text: remove both yellow stones, task: remove, targets: [stone_1, stone_2]}
  # toy car (side view)
  - {id: t-car-01, scene: toy_car, split: test, kind: plan, text: drop a basketball on the car, task: insert, targets: [$new, car_0], direction: [0, 1, 0], props: {$new: {mass_kg: [0.5, 0.7]}}}
  - {id: t-car-02, scene: toy_car, split: test, kind: plan, text: push the car to the left, task: control, targets: [car_0], direction: [-1, 0, 0], outcome: {car_0: {moved: left, min_px: 20}}}
  - {id: t-car-03, scene: toy_car, split: test, kind: plan, text: push the toy car into the box, task: control, targets: [car_0], direction: toward:box_0, outcome: {car_0: {moved: right, min_px: 40}}}
  - {id: t-car-04, scene: toy_car, split: test, kind: plan, text: remove the box, task: remove, targets: [box_0]}
  - {id: t-car-05, scene: toy_car, split: test, kind: plan, text: throw a football at the box, task: insert, targets: [$new, box_0], direction: toward:box_0}
  - {id: t-car-06, scene: toy_car, split: test, kind: plan, text: put a can of soda beside the box, task: insert, targets: [$new, box_0]}
  - {id: t-car-07, scene: toy_car, split: test, kind: plan, text: shove the cardboard box to the right, task: control, targets: [box_0], direction: [1, 0, 0], outcome: {box_0: {moved: right, min_px: 15}}}
  - {id: t-car-08, scene: toy_car, split: test, kind: plan, text: drive the car forward, task: control, targets: [car_0]}
  # the older scenes, new phrasings
  - {id: t-table-01, scene: tabletop, split: test, kind: plan, text: push the left cup gently to the left, task: control, targets: [cup_0], direction: [-1, 0, 0], outcome: {cup_0: {moved: left, min_px: 8}}}
  - {id: t-table-02, scene: tabletop, split: test, kind: plan, text: remove the block on the book, task: remove, targets: [block_0]}
  - {id: t-table-03, scene: tabletop, split: test, kind: plan, text: drop a wooden block on the ball, task: insert, targets: [$new, ball_0], direction: [0, 1, 0]}
  - {id: t-table-04, scene: tabletop, split: test, kind: plan, text: remove both cups, task: remove, targets: [cup_0, cup_1]}
  - {id: t-table-05, scene: tabletop, split: test, kind: plan, text: slide the book to the right, task: control, targets: [book_0], direction: [1, 0, 0], outcome: {book_0: {moved: right, min_px: 15}}}
  - {id: t-coffee-01, scene: coffee, split: test, kind: plan, text: slide the cup to the left, task: control, targets: [cup_0], direction: [-1, 0, 0], outcome: {cup_0: {moved: left, min_px: 20}}}
  - {id: t-coffee-02, scene: coffee, split: test, kind: plan, text: push the spoon to the right, task: control, targets: [spoon_0], direction: [1, 0, 0], outcome: {spoon_0: {moved: right, min_px: 20}}}
  - {id: t-coffee-03, scene: coffee, split: test, kind: plan, text: drop a sugar cube in the cup, task: insert, targets: [$new, cup_0]}
  - {id: t-rocket-01, scene: rocket, split: test, kind: plan, text: launch the rocket into the sky, task: control, targets: [rocket_0], direction: [0, -1, 0], outcome: {rocket_0: {moved: up, min_px: 40, may_leave: true}}}
  - {id: t-moto-01, scene: motorcycle, split: test, kind: plan, text: drop a basketball on the bike, task: insert, targets: [$new, motorcycle_0], direction: [0, 1, 0]}
  - {id: t-cat-01, scene: chelsea, split: test, kind: plan, text: roll a ball of yarn toward the cat, task: insert, targets: [$new, cat_0], direction: toward:cat_0}
  # ---- DEV part: tuned on ----
  # tabletop (synthetic side view)
  - {id: d-tabletop-01, scene: tabletop, split: dev, kind: plan, text: push the red ball to the right, task: control, targets: [ball_0], direction: [1, 0, 0]}
  - {id: d-tabletop-02, scene: tabletop, split: dev, kind: plan, text: gently push the left cup to the left, task: control, targets: [cup_0], direction: [-1, 0, 0], props: {cup_0: {speed: [0.05, 1.5]}}}
  - {id: d-tabletop-03, scene: tabletop, split: dev, kind: plan, text: shove the cup on the right hard toward the camera, task: control, targets: [cup_1], direction: [0, 0, -1]}
  - {id: d-tabletop-04, scene: tabletop, split: dev, kind: plan, text: drop a rubber ball on the book, task: insert, targets: [$new, book_0], direction: [0, 1, 0], props: {$new: {elasticity: [0.7, 0.9]}}}
  - {id: d-tabletop-05, scene: tabletop, split: dev, kind: plan, text: remove the book, task: remove, targets: [book_0]}
  - {id: d-tabletop-06, scene: tabletop, split: dev, kind: plan, text: throw the ball at the right cup, task: control, targets: [ball_0], direction: toward:cup_1}
  - {id: d-tabletop-07, scene: tabletop, split: dev, kind: plan, text: spin the ball counterclockwise, task: control, targets: [ball_0], direction: spin:ccw}
  - {id: d-tabletop-08, scene: tabletop, split: dev, kind: plan, text: knock the green block off the book, task: control, targets: [block_0], direction: [-1, 0, 0]}
  - {id: d-tabletop-09, scene: tabletop, split: dev, kind: plan, text: pull the book toward the camera, task: control, targets: [book_0], direction: [0, 0, -1]}
  - {id: d-tabletop-10, scene: tabletop, split: dev, kind: plan, text: push the book and the ball to the left, task: control, targets: [book_0, ball_0], direction: [-1, 0, 0]}
  - {id: d-tabletop-11, scene: tabletop, split: dev, kind: plan, text: lift the left cup, task: control, targets: [cup_0], direction: [0, -1, 0]}
  - {id: d-tabletop-12, scene: tabletop, split: dev, kind: plan, text: add a heavy steel ball next to the right cup, task: insert, targets: [$new, cup_1], props: {$new: {mass_kg: [1.5, 10]}}}
  - {id: d-tabletop-13, scene: tabletop, split: dev, kind: plan, text: roll a marble toward the book, task: insert, targets: [$new, book_0], direction: toward:book_0}
  - {id: d-tabletop-14, scene: tabletop, split: dev, kind: plan, text: push the blue book away from the camera, task: control, targets: [book_0], direction: [0, 0, 1]}
  - {id: d-tabletop-15, scene: tabletop, split: dev, kind: plan, text: nudge the ball slightly to the right, task: control, targets: [ball_0], direction: [1, 0, 0], props: {ball_0: {speed: [0.01, 1.0]}}}
  - {id: d-tabletop-16, scene: tabletop, split: dev, kind: plan, text: "Please kick the ball really hard to the left!", task: control, targets: [ball_0], direction: [-1, 0, 0], props: {ball_0: {speed: [2.0, 50]}}}
  - {id: d-tabletop-17, scene: tabletop, split: dev, kind: plan, text: push both cups to the right, task: control, targets: [cup_0, cup_1], direction: [1, 0, 0]}
  - {id: d-tabletop-18, scene: tabletop, split: dev, kind: plan, text: slide the cup on the right to the left, task: control, targets: [cup_1], direction: [-1, 0, 0]}
  - {id: d-tabletop-19, scene: tabletop, split: dev, kind: plan, text: spin the nearest cup fast, task: control, targets: [cup_0], direction: spin:cw}
  - {id: d-tabletop-20, scene: tabletop, split: dev, kind: plan, text: toss the green block into the air, task: control, targets: [block_0], direction: [0, -1, 0]}
  - {id: d-tabletop-21, scene: tabletop, split: dev, kind: plan, text: make the red ball bounce, task: control, targets: [ball_0], direction: [0, -1, 0], props: {ball_0: {elasticity: [0.8, 0.9]}}}
  # coffee (real photo, top view)
  - {id: d-coffee-01, scene: coffee, split: dev, kind: plan, text: push the cup to the left, task: control, targets: [cup_0], direction: [-1, 0, 0]}
  - {id: d-coffee-02, scene: coffee, split: dev, kind: plan, text: slide the spoon up, task: control, targets: [spoon_0], direction: [0, -1, 0]}
  - {id: d-coffee-03, scene: coffee, split: dev, kind: plan, text: spin the saucer clockwise, task: control, targets: [saucer_0], direction: spin:cw}
  - {id: d-coffee-04, scene: coffee, split: dev, kind: plan, text: remove the spoon, task: remove, targets: [spoon_0]}
  - {id: d-coffee-05, scene: coffee, split: dev, kind: plan, text: roll a small glass marble at the cup, task: insert, targets: [$new, cup_0], direction: toward:cup_0, props: {$new: {mass_kg: [0.1, 0.5]}}}
  - {id: d-coffee-06, scene: coffee, split: dev, kind: plan, text: flick the spoon off the saucer, task: control, targets: [spoon_0], direction: away_from:saucer_0}
  - {id: d-coffee-07, scene: coffee, split: dev, kind: plan, text: gently push the saucer to the right, task: control, targets: [saucer_0], direction: [1, 0, 0]}
  - {id: d-coffee-08, scene: coffee, split: dev, kind: plan, text: lift the mug, task: control, targets: [cup_0], direction: [0, 0, -1]}
  # astronaut (real photo, side view)
  - {id: d-astronaut-01, scene: astronaut, split: dev, kind: plan, text: push the astronaut to the left, task: control, targets: [astronaut_0], direction: [-1, 0, 0]}
  - {id: d-astronaut-02, scene: astronaut, split: dev, kind: plan, text: throw a red ball at the astronaut, task: insert, targets: [$new, astronaut_0], direction: toward:astronaut_0}
  - {id: d-astronaut-03, scene: astronaut, split: dev, kind: plan, text: remove the flag, task: remove, targets: [flag_0]}
  - {id: d-astronaut-04, scene: astronaut, split: dev, kind: plan, text: make the shuttle model fly up, task: control, targets: [shuttle_0], direction: [0, -1, 0]}
  - {id: d-astronaut-05, scene: astronaut, split: dev, kind: plan, text: spin the astronaut slowly, task: control, targets: [astronaut_0], direction: spin:cw}
  # rocket (real photo, side view)
  - {id: d-rocket-01, scene: rocket, split: dev, kind: plan, text: launch the rocket, task: control, targets: [rocket_0], direction: [0, -1, 0]}
  - {id: d-rocket-02, scene: rocket, split: dev, kind: plan, text: push the rocket to the left, task: control, targets: [rocket_0], direction: [-1, 0, 0]}
  - {id: d-rocket-03, scene: rocket, split: dev, kind: plan, text: remove the launch tower, task: remove, targets: [tower_0]}
  - {id: d-rocket-04, scene: rocket, split: dev, kind: plan, text: drop a boulder on the rocket, task: insert, targets: [$new, rocket_0], direction: [0, 1, 0], props: {$new: {mass_kg: [2, 10]}}}
  - {id: d-rocket-05, scene: rocket, split: dev, kind: plan, text: make the rocket fly away from the camera, task: control, targets: [rocket_0], direction: [0, 0, 1]}
  # motorcycle (real photo, side view)
  - {id: d-motorcycle-01, scene: motorcycle, split: dev, kind: plan, text: push the motorcycle to the left, task: control, targets: [motorcycle_0], direction: [-1, 0, 0]}
  - {id: d-motorcycle-02, scene: motorcycle, split: dev, kind: plan, text: knock the helmet off the motorcycle, task: control, targets: [helmet_0], direction: [1, 0, 0]}
  - {id: d-motorcycle-03, scene: motorcycle, split: dev, kind: plan, text: remove the red toolbox, task: remove, targets: [toolbox_0]}
  - {id: d-motorcycle-04, scene: motorcycle, split: dev, kind: plan, text: drop a wooden block on the helmet, task: insert, targets: [$new, helmet_0], direction: [0, 1, 0], props: {$new: {friction: [0.3, 0.7]}}}
  - {id: d-motorcycle-05, scene: motorcycle, split: dev, kind: plan, text: pull the bike toward the camera, task: control, targets: [motorcycle_0], direction: [0, 0, -1]}
  - {id: d-motorcycle-06, scene: motorcycle, split: dev, kind: plan, text: kick the toolbox to the right hard, task: control, targets: [toolbox_0], direction: [1, 0, 0]}
  # china (real photo, side view)
  - {id: d-china-01, scene: china, split: dev, kind: plan, text: drop a ball on the temple, task: insert, targets: [$new, temple_0], direction: [0, 1, 0]}
  - {id: d-china-02, scene: china, split: dev, kind: plan, text: remove the tree, task: remove, targets: [tree_0]}
  - {id: d-china-03, scene: china, split: dev, kind: plan, text: throw a rock at the temple, task: insert, targets: [$new, temple_0], direction: toward:temple_0}
  - {id: d-china-04, scene: china, split: dev, kind: plan, text: add a big red box to the left of the tree, task: insert, targets: [$new, tree_0]}
  # chelsea (real photo, side view)
  - {id: d-chelsea-01, scene: chelsea, split: dev, kind: plan, text: push the cat to the right, task: control, targets: [cat_0], direction: [1, 0, 0]}
  - {id: d-chelsea-02, scene: chelsea, split: dev, kind: plan, text: drop a bouncy yellow ball on the cat, task: insert, targets: [$new, cat_0], direction: [0, 1, 0], props: {$new: {elasticity: [0.8, 0.9]}}}
  # a second round of paraphrases (four of them needed lexicon additions: take off, tip over,
  # toward the top right, blast)
  - {id: d-tabletop-22, scene: tabletop, split: dev, kind: plan, text: give the ball a gentle nudge to the left, task: control, targets: [ball_0], direction: [-1, 0, 0]}
  - {id: d-tabletop-23, scene: tabletop, split: dev, kind: plan, text: send the left cup flying to the right, task: control, targets: [cup_0], direction: [1, 0, 0]}
  - {id: d-tabletop-24, scene: tabletop, split: dev, kind: plan, text: "could you drag the book to the right a little?", task: control, targets: [book_0], direction: [1, 0, 0]}
  - {id: d-tabletop-25, scene: tabletop, split: dev, kind: plan, text: hit the ball hard toward the book, task: control, targets: [ball_0], direction: toward:book_0}
  - {id: d-tabletop-26, scene: tabletop, split: dev, kind: plan, text: remove both cups, task: remove, targets: [cup_0, cup_1]}
  - {id: d-tabletop-27, scene: tabletop, split: dev, kind: plan, text: delete the ball and the block, task: remove, targets: [ball_0, block_0]}
  - {id: d-tabletop-28, scene: tabletop, split: dev, kind: plan, text: pick up the left cup, task: control, targets: [cup_0], direction: [0, -1, 0]}
  - {id: d-coffee-09, scene: coffee, split: dev, kind: plan, text: rotate the spoon anticlockwise, task: control, targets: [spoon_0], direction: spin:ccw}
  - {id: d-coffee-10, scene: coffee, split: dev, kind: plan, text: move the saucer away from the camera, task: control, targets: [saucer_0], direction: [0, 0, 1]}
  - {id: d-coffee-11, scene: coffee, split: dev, kind: plan, text: push the spoon towards the top right, task: control, targets: [spoon_0], direction: [1, -1, 0]}
  - {id: d-rocket-06, scene: rocket, split: dev, kind: plan, text: make the rocket take off, task: control, targets: [rocket_0], direction: [0, -1, 0]}
  - {id: d-rocket-07, scene: rocket, split: dev, kind: plan, text: blast the rocket off into the sky, task: control, targets: [rocket_0], direction: [0, -1, 0]}
  - {id: d-astronaut-06, scene: astronaut, split: dev, kind: plan, text: "drop a beach ball onto the astronaut's head", task: insert, targets: [$new, astronaut_0], direction: [0, 1, 0]}
  - {id: d-astronaut-07, scene: astronaut, split: dev, kind: plan, text: get rid of the flag, task: remove, targets: [flag_0]}
  - {id: d-china-05, scene: china, split: dev, kind: plan, text: throw a stone at the tree, task: insert, targets: [$new, tree_0], direction: toward:tree_0}
  - {id: d-china-06, scene: china, split: dev, kind: plan, text: place a wooden crate beside the temple, task: insert, targets: [$new, temple_0], props: {$new: {friction: [0.3, 0.7]}}}
  - {id: d-motorcycle-07, scene: motorcycle, split: dev, kind: plan, text: tip over the motorcycle, task: control, targets: [motorcycle_0]}
  - {id: d-chelsea-03, scene: chelsea, split: dev, kind: plan, text: make the cat jump, task: control, targets: [cat_0], direction: [0, -1, 0]}
  # automatic labels (no nouns but 'object'): colour, shape and position do the picking
  - {id: d-coffee_auto-01, scene: coffee_auto, split: dev, kind: plan, text: push the orange round object to the left, task: control, targets: [orange_round_object], direction: [-1, 0, 0]}
  - {id: d-coffee_auto-02, scene: coffee_auto, split: dev, kind: plan, text: remove the brown object, task: remove, targets: [brown_irregular_object]}
  - {id: d-coffee_auto-03, scene: coffee_auto, split: dev, kind: plan, text: roll a marble at the tall object, task: insert, targets: [$new, orange_tall_object], direction: toward:orange_tall_object}
  - {id: d-coffee_auto-04, scene: coffee_auto, split: dev, kind: plan, text: push the brown one up, task: control, targets: [brown_irregular_object], direction: [0, -1, 0]}
  - {id: d-coffee_auto-05, scene: coffee_auto, split: dev, kind: plan, text: spin the round object counterclockwise, task: control, targets: [orange_round_object], direction: spin:ccw}
  - {id: d-coffee_auto-06, scene: coffee_auto, split: dev, kind: plan, text: slide the rightmost object to the right, task: control, targets: [orange_tall_object], direction: [1, 0, 0]}
  # out of scope or unclear: a reason, never a guess or a crash
  - {id: d-coffee-12, scene: coffee, split: dev, kind: plan, text: make the cup melt, task: unsupported}
  - {id: d-coffee-13, scene: coffee, split: dev, kind: plan, text: paint the saucer blue, task: unsupported}
  - {id: d-coffee-14, scene: coffee, split: dev, kind: plan, text: pour more coffee into the cup, task: unsupported}
  - {id: d-coffee-15, scene: coffee, split: dev, kind: plan, text: drop the spoon, task: unsupported}
  - {id: d-astronaut-08, scene: astronaut, split: dev, kind: plan, text: "what is in this picture?", task: unsupported}
  - {id: d-astronaut-09, scene: astronaut, split: dev, kind: plan, text: make the astronaut dance, task: unsupported}
  - {id: d-tabletop-29, scene: tabletop, split: dev, kind: plan, text: push the elephant to the left, task: unsupported}
  - {id: d-tabletop-30, scene: tabletop, split: dev, kind: plan, text: push the cup, task: unsupported}
  - {id: d-tabletop-31, scene: tabletop, split: dev, kind: plan, text: "", task: unsupported}
  - {id: d-tabletop-32, scene: tabletop, split: dev, kind: plan, text: asdf qwerty zxcv, task: unsupported}
  - {id: d-motorcycle-08, scene: motorcycle, split: dev, kind: plan, text: shake the motorcycle, task: unsupported}
  - {id: d-rocket-08, scene: rocket, split: dev, kind: plan, text: push the tower, task: unsupported}
  - {id: d-china-07, scene: china, split: dev, kind: plan, text: push the temple to the left, task: unsupported}
  - {id: d-coffee_auto-07, scene: coffee_auto, split: dev, kind: plan, text: spin the orange object, task: unsupported}
  - {id: d-coffee_auto-08, scene: coffee_auto, split: dev, kind: plan, text: push the cup to the left, task: unsupported}
  # dev cases on the PhysGen-style scenes (written after the test part; tuned on)
  - {id: d-pool-01, scene: pool, split: dev, kind: plan, text: remove the 9 ball, task: remove, targets: [ball_9]}
  - {id: d-pool-02, scene: pool, split: dev, kind: plan, text: push the cue ball toward the 8 ball, task: control, targets: [cue], direction: toward:ball_8, outcome: {cue: {moved: right, min_px: 100}}}
  - {id: d-pool-03, scene: pool, split: dev, kind: plan, text: take away the green 6 ball, task: remove, targets: [ball_6]}
  - {id: d-pool-04, scene: pool, split: dev, kind: plan, text: remove all the solid balls, task: remove, targets: [ball_1, ball_2, ball_3, ball_4, ball_5, ball_6, ball_7, ball_8]}
  - {id: d-pool-05, scene: pool, split: dev, kind: plan, text: slide the cue ball down, task: control, targets: [cue], direction: [0, 1, 0], outcome: {cue: {moved: down, min_px: 20}}}
  - {id: d-pool-06, scene: pool, split: dev, kind: plan, text: remove the fifteen ball, task: remove, targets: [ball_15]}
  - {id: d-pool-07, scene: pool, split: dev, kind: plan, text: drop a golf ball next to the cue ball, task: insert, targets: [$new, cue]}
  - {id: d-pool-08, scene: pool, split: dev, kind: plan, text: remove the white ball, task: remove, targets: [cue]}
  - {id: d-bshelf-01, scene: ball_shelf, split: dev, kind: plan, text: push the 8 ball to the left, task: control, targets: [ball_8], direction: [-1, 0, 0], outcome: {ball_8: {moved: left, min_px: 10}}}
  - {id: d-bshelf-02, scene: ball_shelf, split: dev, kind: plan, text: roll the cue ball off the shelf, task: control, targets: [cue], direction: [1, 0, 0], outcome: {cue: {moved: right, min_px: 60, may_leave: true}}}
  - {id: d-bshelf-03, scene: ball_shelf, split: dev, kind: plan, text: remove the rightmost ball, task: remove, targets: [ball_5]}
  - {id: d-bshelf-04, scene: ball_shelf, split: dev, kind: plan, text: remove the first two balls, task: remove, targets: [ball_3, ball_8]}
  - {id: d-bshelf-05, scene: ball_shelf, split: dev, kind: plan, text: gently push the orange ball to the left, task: control, targets: [ball_5], direction: [-1, 0, 0], outcome: {ball_5: {moved: left, min_px: 8}}}
  - {id: d-dom-01, scene: dominoes, split: dev, kind: plan, text: remove the fourth domino, task: remove, targets: [domino_4]}
  - {id: d-dom-02, scene: dominoes, split: dev, kind: plan, text: knock over domino 2, task: control, targets: [domino_2]}
  - {id: d-dom-03, scene: dominoes, split: dev, kind: plan, text: remove the second to last domino, task: remove, targets: [domino_5]}
  - {id: d-dom-04, scene: dominoes, split: dev, kind: plan, text: push the ball into domino 1, task: control, targets: [ball_0], direction: toward:domino_1, outcome: {ball_0: {moved: right, min_px: 60}}}
  - {id: d-dom-05, scene: dominoes, split: dev, kind: plan, text: remove the rightmost domino, task: remove, targets: [domino_6]}
  - {id: d-dom-06, scene: dominoes, split: dev, kind: plan, text: get rid of the dominoes, task: remove, targets: [domino_1, domino_2, domino_3, domino_4, domino_5, domino_6]}
  - {id: d-ute-01, scene: utensils, split: dev, kind: plan, text: remove the small spoon, task: remove, targets: [spoon_1]}
  - {id: d-ute-02, scene: utensils, split: dev, kind: plan, text: push the big spoon to the right, task: control, targets: [spoon_0], direction: [1, 0, 0], outcome: {spoon_0: {moved: right, min_px: 15}}}
  - {id: d-ute-03, scene: utensils, split: dev, kind: plan, text: remove the cutlery, task: remove, targets: [spoon_0, spoon_1, fork_0, knife_0]}
  - {id: d-ute-04, scene: utensils, split: dev, kind: plan, text: slide the knife to the left, task: control, targets: [knife_0], direction: [-1, 0, 0], outcome: {knife_0: {moved: left, min_px: 15}}}
  - {id: d-ute-05, scene: utensils, split: dev, kind: plan, text: remove the bottom left thing, task: remove, targets: [napkin_0]}
  - {id: d-ute-06, scene: utensils, split: dev, kind: plan, text: drop an orange on the plate, task: insert, targets: [$new, plate_0]}
  - {id: d-books-01, scene: books, split: dev, kind: plan, text: remove the blue book, task: remove, targets: [book_1]}
  - {id: d-books-02, scene: books, split: dev, kind: plan, text: remove the last book, task: remove, targets: [book_4]}
  - {id: d-books-03, scene: books, split: dev, kind: plan, text: remove the widest book, task: remove, targets: [book_4]}
  - {id: d-books-04, scene: books, split: dev, kind: plan, text: push the candle to the left, task: control, targets: [candle_0], direction: [-1, 0, 0]}
  - {id: d-books-05, scene: books, split: dev, kind: plan, text: remove all of the books, task: remove, targets: [book_0, book_1, book_2, book_3, book_4]}
  - {id: d-books-06, scene: books, split: dev, kind: plan, text: drop a tennis ball on the candle, task: insert, targets: [$new, candle_0], direction: [0, 1, 0], props: {$new: {mass_kg: [0.1, 0.1]}}}
  - {id: d-mugs-01, scene: mugs, split: dev, kind: plan, text: push the cup to the left, task: control, targets: [cup_0], direction: [-1, 0, 0], outcome: {cup_0: {moved: left, min_px: 10}}}
  - {id: d-mugs-02, scene: mugs, split: dev, kind: plan, text: remove the mug, task: remove, targets: [mug_0]}
  - {id: d-mugs-03, scene: mugs, split: dev, kind: plan, text: slide the glass to the right, task: control, targets: [glass_0], direction: [1, 0, 0], outcome: {glass_0: {moved: right, min_px: 10}}}
  - {id: d-mugs-04, scene: mugs, split: dev, kind: plan, text: drop a marble into the mug, task: insert, targets: [$new, mug_0], direction: [0, 1, 0]}
  - {id: d-pig-01, scene: pig_ball, split: dev, kind: plan, text: push the green ball to the right, task: control, targets: [ball_0], direction: [1, 0, 0], outcome: {ball_0: {moved: right, min_px: 15, may_leave: true}}}
  - {id: d-pig-02, scene: pig_ball, split: dev, kind: plan, text: remove the pig, task: remove, targets: [pig_0]}
  - {id: d-pig-03, scene: pig_ball, split: dev, kind: plan, text: push the pink pig to the left, task: control, targets: [pig_0], direction: [-1, 0, 0], outcome: {pig_0: {moved: left, min_px: 10, may_leave: true}}}
  - {id: d-stone-01, scene: stones, split: dev, kind: plan, text: remove the top stone, task: remove, targets: [stone_2]}
  - {id: d-stone-02, scene: stones, split: dev, kind: plan, text: push the wooden block to the right, task: control, targets: [cube_0], direction: [1, 0, 0], outcome: {cube_0: {moved: right, min_px: 10}}}
  - {id: d-stone-03, scene: stones, split: dev, kind: plan, text: remove the wood, task: remove, targets: [cube_0]}
  - {id: d-stone-04, scene: stones, split: dev, kind: plan, text: remove the smallest stone, task: remove, targets: [stone_2]}
  - {id: d-car-01, scene: toy_car, split: dev, kind: plan, text: push the car to the right, task: control, targets: [car_0], direction: [1, 0, 0], outcome: {car_0: {moved: right, min_px: 15}}}
  - {id: d-car-02, scene: toy_car, split: dev, kind: plan, text: drop a brick on the box, task: insert, targets: [$new, box_0], direction: [0, 1, 0], props: {$new: {mass_kg: [1.5, 4]}}}
  - {id: d-car-03, scene: toy_car, split: dev, kind: plan, text: remove the toy, task: remove, targets: [car_0]}
  # the thing before the verb does it; the one after 'off' is where it leaves from
  - {id: d-coffee-16, scene: coffee, split: dev, kind: plan, text: make the cup slide off the saucer, task: control, targets: [cup_0]}
  - {id: d-coffee-17, scene: coffee, split: dev, kind: plan, text: the spoon slides off the saucer, task: control, targets: [spoon_0]}
  - {id: d-car-05, scene: toy_car, split: dev, kind: plan, text: let the toy car roll away from the box, task: control, targets: [car_0]}
  # a gust, what an action is 'on', a ball bounced 'off' something
  - {id: d-coffee-18, scene: coffee, split: dev, kind: plan, text: blow the spoon away, task: control, targets: [spoon_0]}
  - {id: d-coffee-19, scene: coffee, split: dev, kind: plan, text: blow gently on the spoon, task: control, targets: [spoon_0]}
  - {id: d-astronaut-10, scene: astronaut, split: dev, kind: plan, text: bounce a ball off the shuttle model, task: insert, targets: [$new, shuttle_0]}
