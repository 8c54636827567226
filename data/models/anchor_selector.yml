%YAML:1.0
---
rovar_anchor_selector:
   format_version: 1
   options:
      k: 3
      model: logreg
      use_power: 1
      validation_fraction: 2.0000000000000001e-01
      seed: "42"
      max_slots: 8
      max_train_samples: 4000
   main:
      kind: logreg
      max_slots: 8
      power: 1
      fp: 1
      c: 1.
      gamma_scale: 1.
      learning_rate: 2.9999999999999999e-01
      iterations: 100
      max_depth: 10
      min_samples: 5
      trees: 50
      mean: !!opencv-matrix
         rows: 40
         cols: 1
         dt: f
         data: [ 0., 3.87387347e+00, -8.19455566e+01, -8.49669189e+01,
             3.02136207e+00, 0., 6.47750425e+00, -8.48545685e+01,
             -8.81522064e+01, 3.29763556e+00, 0., 9.97004032e+00,
             -8.73081131e+01, -9.10337143e+01, 3.72560215e+00, 0.,
             1.26812038e+01, -8.81671295e+01, -9.12547531e+01,
             3.08762598e+00, 0., 1.45625391e+01, -9.05372238e+01,
             -9.59985123e+01, 5.46128607e+00, 0., 1.69051266e+01,
             -9.04944153e+01, -9.46712875e+01, 4.17687559e+00, 0.,
             2.07653770e+01, -9.03972855e+01, -9.29694672e+01,
             2.57218051e+00, 0., 0., 0., 0., 0. ]
      stddev: !!opencv-matrix
         rows: 40
         cols: 1
         dt: f
         data: [ 1., 1.86950219e+00, 3.22239637e+00, 4.67703629e+00,
             2.49815726e+00, 1., 2.76913357e+00, 2.52871847e+00,
             4.52289438e+00, 2.87247109e+00, 1., 3.97447824e+00,
             2.90716529e+00, 5.39411211e+00, 3.24102402e+00, 1.,
             4.41845798e+00, 2.28882074e+00, 4.35678482e+00,
             2.79576445e+00, 1., 3.99803281e+00, 3.02671480e+00,
             6.96096849e+00, 4.53235054e+00, 1., 3.85995960e+00,
             2.62028432e+00, 6.55464649e+00, 4.35396910e+00, 1.,
             5.07427788e+00, 1.44790697e+00, 2.60872531e+00,
             1.98243189e+00, 1., 1., 1., 1., 1. ]
      slots:
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 1200.
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 41
                  dt: f
                  data: [ 4.15608883e-02, 4.13201712e-02,
                      -1.21232616e-02, 6.96869642e-02, 5.10099828e-02,
                      -5.61055029e-03, 4.13201712e-02, 1.10726833e-01,
                      -5.47819305e-03, -1.98974777e-02, 2.65075061e-02,
                      4.13201712e-02, 6.82344437e-02, -1.74042918e-02,
                      -2.95479186e-02, 3.35658379e-02, 4.13201712e-02,
                      -2.72567831e-02, -2.51615960e-02, -9.32729803e-03,
                      -6.06380356e-03, -4.85228039e-02, -7.95133859e-02,
                      -9.23635066e-02, -3.96173596e-02, -8.34723527e-04,
                      -1.96165711e-01, -6.68350607e-02, -3.51539142e-02,
                      -3.84658016e-02, 3.67519483e-02, -1.71365097e-01,
                      5.26266396e-02, -1.01094099e-03, -5.89101436e-03,
                      7.01357098e-03, -4.13201712e-02, 0., 0., 0., 0. ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 1200.
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 42
                  dt: f
                  data: [ 5.10321036e-02, 5.07429019e-02,
                      -6.99267536e-02, 4.66355458e-02, 1.09369624e-02,
                      3.96796465e-02, 5.07429019e-02, 5.46247661e-02,
                      5.97460605e-02, 6.31565824e-02, -4.68483046e-02,
                      5.07429019e-02, 6.05833866e-02, -4.19365019e-02,
                      7.38473283e-03, -4.99069318e-02, 5.07429019e-02,
                      5.35144890e-03, -5.32326400e-02, -1.16858482e-02,
                      -2.53697298e-02, -3.41876633e-02, 1.03999740e-02,
                      -8.24724659e-02, -5.91839738e-02, 3.58218290e-02,
                      -2.37445205e-01, -6.26565441e-02, 5.89036755e-03,
                      -4.58040386e-02, 7.25004673e-02, -1.66595504e-01,
                      -4.29232372e-03, -3.31024751e-02, -2.77882963e-02,
                      1.23900175e-02, -5.07429019e-02, 0., 0., 0., 0.,
                      -4.80548650e-01 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 1200.
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 43
                  dt: f
                  data: [ 2.75318082e-02, 2.74080615e-02, 9.50663760e-02,
                      4.64127585e-02, 3.21784280e-02, -3.75871634e-04,
                      2.74080615e-02, -8.62709358e-02, 4.61386256e-02,
                      -3.07771401e-03, 4.54637259e-02, 2.74080615e-02,
                      1.69902518e-02, 3.71485054e-02, 5.74022606e-02,
                      -6.22145310e-02, 2.74080615e-02, 4.22743075e-02,
                      -1.06140533e-02, -1.12988912e-02, 8.91845208e-03,
                      -4.07422818e-02, -1.93322096e-02, -6.47130609e-02,
                      -3.25385965e-02, 6.75870385e-03, -2.15592265e-01,
                      -5.41706244e-03, -8.66291001e-02, -4.06934768e-02,
                      9.12703574e-03, -2.75576800e-01, -1.41341090e-02,
                      2.22227001e-03, -4.10327949e-02, 5.56190126e-02,
                      -2.74080615e-02, 0., 0., 0., 0., -5.89634836e-01,
                      -5.23613632e-01 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 1200.
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 44
                  dt: f
                  data: [ 4.36544940e-02, 4.34443913e-02, 8.49672481e-02,
                      8.20816830e-02, 5.04035540e-02, 1.15133375e-02,
                      4.34443913e-02, 1.08992517e-01, 3.25795747e-02,
                      1.10788262e-02, 1.12362588e-02, 4.34443913e-02,
                      1.93264127e-01, -6.18418539e-03, 6.06609625e-04,
                      -6.55683409e-03, 4.34443913e-02, 1.20432839e-01,
                      9.20761004e-02, 5.23930974e-02, -6.26679510e-03,
                      -1.36210427e-01, -9.18632299e-02, -1.83005393e-01,
                      -8.63014758e-02, 1.03337727e-02, -2.23342672e-01,
                      -1.94075376e-01, -6.92213923e-02, -4.87829596e-02,
                      3.17815095e-02, -4.15003449e-01, 1.53382212e-01,
                      -1.72388196e-01, -6.71778321e-02, -3.75064127e-02,
                      -4.34443913e-02, 0., 0., 0., 0., -7.90920079e-01,
                      -7.06059456e-01, -7.89259017e-01 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 1.1793000000000000e+03
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 45
                  dt: f
                  data: [ -1.43328989e-02, -1.41628794e-02,
                      6.68146163e-02, -4.67709303e-02, 1.42907025e-02,
                      -8.70851427e-02, -1.41628794e-02, 6.84380010e-02,
                      1.86982856e-03, 9.62528028e-03, -1.35094374e-02,
                      -1.41628794e-02, 1.30538210e-01, 1.94111839e-02,
                      -9.21498705e-03, 3.27484980e-02, -1.41628794e-02,
                      9.40552354e-02, 3.42474952e-02, 4.70873415e-02,
                      -4.53408584e-02, -1.41628794e-02, -1.02854418e-02,
                      1.53307304e-01, 8.06639045e-02, -2.15078369e-02,
                      -4.36734438e-01, -6.28637075e-02, -1.05163306e-01,
                      -5.43440171e-02, 1.85231101e-02, -4.97449875e-01,
                      9.63068753e-02, -6.02228530e-02, -2.44778078e-02,
                      -1.17741851e-02, 1.41628794e-02, 0., 0., 0., 0.,
                      -1.09935427e+00, -1.17468309e+00, -1.07437420e+00,
                      -1.02223444e+00 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 9.7919999999999993e+02
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 46
                  dt: f
                  data: [ -9.31767374e-02, -9.25964117e-02,
                      -9.52172428e-02, 1.96853355e-02, 8.02303478e-03,
                      1.03712874e-02, -9.25964117e-02, -1.19036317e-01,
                      4.31599803e-02, 1.11374576e-02, 2.04584412e-02,
                      -9.25964117e-02, -1.45154344e-02, -4.98706251e-02,
                      -2.87969876e-02, 3.19417869e-03, -9.25964117e-02,
                      -2.20843442e-02, 5.71961887e-03, -1.73623208e-02,
                      3.17389145e-02, -9.25964117e-02, 2.04332490e-02,
                      -2.68872865e-02, -2.24140082e-02, 1.64690278e-02,
                      -9.25964117e-02, 1.41885981e-03, 2.07567886e-01,
                      7.36765862e-02, 1.40017224e-02, -5.01130283e-01,
                      -4.65604104e-02, -1.01873629e-01, -7.42280260e-02,
                      2.32729577e-02, 9.25964117e-02, 0., 0., 0., 0.,
                      -1.41056752e+00, -1.36605167e+00, -1.42382467e+00,
                      -1.43409812e+00, -1.39072227e+00 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 3.5039999999999998e+02
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 47
                  dt: f
                  data: [ -1.73705086e-01, -1.70922324e-01,
                      -1.45652900e-02, 2.06303392e-02, -2.66807210e-02,
                      7.65623525e-02, -1.70922324e-01, -8.06044713e-02,
                      3.73474918e-02, 2.38024481e-02, -4.60118707e-03,
                      -1.70922324e-01, 8.14297423e-03, 7.21023604e-02,
                      2.81669535e-02, 1.77961793e-02, -1.70922324e-01,
                      7.21487356e-03, -4.83086742e-02, -1.90969091e-02,
                      -9.78918094e-03, -1.70922324e-01, 1.30438328e-01,
                      -3.44699547e-02, -9.65486094e-03, -8.19103606e-03,
                      -1.70922324e-01, -3.83903831e-02, -1.41933352e-01,
                      -2.78668348e-02, -4.34657559e-02, -1.70922324e-01,
                      -5.87003268e-02, 1.59813970e-01, 8.42558816e-02,
                      5.84876444e-03, 1.70922324e-01, 0., 0., 0., 0.,
                      -1.37454891e+00, -1.46244478e+00, -1.45658672e+00,
                      -1.47376633e+00, -1.46032202e+00, -1.39940596e+00 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 1
            constant_margin: -1000.
   range_only:
      kind: logreg
      max_slots: 8
      power: 0
      fp: 0
      c: 1.
      gamma_scale: 1.
      learning_rate: 2.9999999999999999e-01
      iterations: 100
      max_depth: 10
      min_samples: 5
      trees: 50
      mean: !!opencv-matrix
         rows: 16
         cols: 1
         dt: f
         data: [ 0., 3.87387347e+00, 0., 6.47750425e+00, 0.,
             9.97004032e+00, 0., 1.26812038e+01, 0., 1.45625391e+01, 0.,
             1.69051266e+01, 0., 2.07653770e+01, 0., 0. ]
      stddev: !!opencv-matrix
         rows: 16
         cols: 1
         dt: f
         data: [ 1., 1.86950219e+00, 1., 2.76913357e+00, 1.,
             3.97447824e+00, 1., 4.41845798e+00, 1., 3.99803281e+00, 1.,
             3.85995960e+00, 1., 5.07427788e+00, 1., 1. ]
      slots:
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 1200.
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 17
                  dt: f
                  data: [ 3.80023159e-02, 3.77678499e-02,
                      -4.65332568e-02, 3.77678499e-02, 1.20133080e-01,
                      3.77678499e-02, 1.81628734e-01, 3.77678499e-02,
                      -8.51359218e-02, -1.68523341e-02, -4.66388725e-02,
                      -2.38602787e-01, -2.87736836e-03, -2.13402748e-01,
                      1.88690629e-02, -3.77678499e-02, 0. ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 1200.
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 18
                  dt: f
                  data: [ 4.96888310e-02, 4.94005457e-02,
                      -9.69171450e-02, 4.94005457e-02, -2.57138275e-02,
                      4.94005457e-02, 1.61881134e-01, 4.94005457e-02,
                      -1.20027224e-03, -2.57477555e-02, 2.54424755e-02,
                      -2.68467993e-01, -3.45990658e-02, -2.07853273e-01,
                      2.16016807e-02, -4.94005457e-02, 0.,
                      -4.63657141e-01 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 1200.
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 19
                  dt: f
                  data: [ 2.19484605e-02, 2.18484160e-02, 8.85967612e-02,
                      2.18484160e-02, -9.64052454e-02, 2.18484160e-02,
                      1.50856525e-02, 2.18484160e-02, 1.40422052e-02,
                      -2.88177691e-02, -3.12553868e-02, -2.09605992e-01,
                      3.68242338e-02, -3.16474110e-01, 4.12589498e-02,
                      -2.18484160e-02, 0., -5.70181131e-01,
                      -5.09406388e-01 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 1200.
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 20
                  dt: f
                  data: [ 4.34319302e-02, 4.32208851e-02, 3.92234996e-02,
                      4.32208851e-02, 1.04520142e-01, 4.32208851e-02,
                      2.36719966e-01, 4.32208851e-02, 1.25577329e-02,
                      -1.10832535e-01, -4.40425314e-02, -3.02124709e-01,
                      -1.07604787e-01, -4.78668660e-01, 2.35251024e-01,
                      -4.32208851e-02, 0., -7.45170236e-01,
                      -6.70942008e-01, -7.56808281e-01 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 1.1793000000000000e+03
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 21
                  dt: f
                  data: [ -1.50943613e-02, -1.49198696e-02,
                      9.15558785e-02, -1.49198696e-02, 1.17104419e-01,
                      -1.49198696e-02, 4.05411748e-03, -1.49198696e-02,
                      6.08413257e-02, -1.49198696e-02, -2.12301724e-02,
                      -4.12240267e-01, -8.28909203e-02, -4.61885303e-01,
                      1.74585760e-01, 1.49198696e-02, 0.,
                      -1.10608852e+00, -1.18204510e+00, -1.07835209e+00,
                      -1.02548063e+00 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 9.7919999999999993e+02
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 22
                  dt: f
                  data: [ -9.34104249e-02, -9.28215757e-02,
                      -2.21280411e-01, -9.28215757e-02, -2.65002698e-01,
                      -9.28215757e-02, -7.62537913e-03, -9.28215757e-02,
                      5.60127124e-02, -9.28215757e-02, 6.02885112e-02,
                      -9.28215757e-02, -4.47806120e-02, -4.72100317e-01,
                      -7.29947537e-02, 9.28215757e-02, 0.,
                      -1.43385923e+00, -1.38476849e+00, -1.44078755e+00,
                      -1.45058417e+00, -1.40392148e+00 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 0
            model:
               format: 3
               classifier: Logistic Regression Classifier
               alpha: 3.5039999999999998e+02
               iterations: 100
               norm: 1
               train_method: 0
               learnt_thetas: !!opencv-matrix
                  rows: 1
                  cols: 23
                  dt: f
                  data: [ -1.78508148e-01, -1.75622001e-01,
                      5.39051406e-02, -1.75622001e-01, -7.41985738e-02,
                      -1.75622001e-01, 2.58161854e-02, -1.75622001e-01,
                      5.60576376e-03, -1.75622001e-01, 9.74220261e-02,
                      -1.75622001e-01, -2.63315514e-02, -1.75622001e-01,
                      -1.15847103e-01, 1.75622001e-01, 0.,
                      -1.38878381e+00, -1.47253907e+00, -1.46862876e+00,
                      -1.49594259e+00, -1.46932721e+00, -1.41386533e+00 ]
               n_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
               o_labels: !!opencv-matrix
                  rows: 2
                  cols: 1
                  dt: i
                  data: [ 0, 1 ]
         -
            constant: 1
            constant_margin: -1000.
