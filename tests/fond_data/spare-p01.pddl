(define (problem spare-1) (:domain spare) (:init (at0) (spare0)) (:goal (at2)))
