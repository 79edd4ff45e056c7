# The render farm as a Kubernetes Indexed Job: each of the 8 completions
# renders one frame of a turntable, picked by JOB_COMPLETION_INDEX, into a
# shared volume (the same command as deploy/slurm/render-array.sbatch).
# For bands of one image, use `--tile $((JOB_COMPLETION_INDEX + 1))/8
# -o /out/part_$((JOB_COMPLETION_INDEX + 1)).png` and run `vitrum merge`
# afterwards (README.md). Image: deploy/kubernetes/Dockerfile.
apiVersion: batch/v1
kind: Job
metadata:
  name: vitrum-turntable
  labels:
    app: vitrum
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 4
  backoffLimit: 2
  template:
    metadata:
      labels:
        app: vitrum
    spec:
      restartPolicy: Never
      containers:
        - name: render
          image: vitrum:latest
          imagePullPolicy: IfNotPresent
          command: ["/bin/sh", "-c"]
          args:
            - >-
              vitrum render --scene wineglass --turntable 8
              --frames "$JOB_COMPLETION_INDEX"
              --width 800 --height 800 --progress json
              -o /out/frame_%04d.png
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
          volumeMounts:
            - name: out
              mountPath: /out
      volumes:
        - name: out
          persistentVolumeClaim:
            claimName: vitrum-frames
